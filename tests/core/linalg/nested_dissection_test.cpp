// nestedDissectionOrdering and the SupernodalCholesky options (ordering, threads).
// Tolerances: as in supernodal_cholesky_test.cpp — Cholesky is backward stable, ‖A x − b‖ ≤
// c·n·ε·‖A‖‖x‖ (Higham, Thm 10.4); for these grids (κ ≤ 8/shift ≤ 1e3, n ≤ 2.3e4) c·n·ε·κ ≤ 1e-8·c,
// and 1e-10 on the relative residual leaves a margin of ~10² over n·ε (the bound is far from tight
// for a Laplacian: measured residuals are ~1e-15). The grid with coupled vertices below: κ ≤
// (shift + 2·max degree)/shift ≲ 4e2 (Gershgorin; the Laplacian part is positive semidefinite),
// n = 4e3, the same orders.
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <complex>
#include <optional>
#include <random>

#include "core/common/threads.h"
#include "core/linalg/nested_dissection.h"
#include "core/linalg/supernodal_cholesky.h"

namespace mf {
namespace {

using Complex = std::complex<double>;
template <typename T>
using Sparse = Eigen::SparseMatrix<T, Eigen::ColMajor, int>;

// a×b grid graph (4-neighbours), vertex x + a·y at the point (x, y, 0).
struct Grid {
  AdjacencyGraph graph;
  std::vector<Vec3> points;
};
Grid grid(int a, int b) {
  Grid g;
  for (int y = 0; y < b; ++y)
    for (int x = 0; x < a; ++x) {
      if (x > 0) g.graph.adjacency.push_back(x - 1 + a * y);
      if (x + 1 < a) g.graph.adjacency.push_back(x + 1 + a * y);
      if (y > 0) g.graph.adjacency.push_back(x + a * (y - 1));
      if (y + 1 < b) g.graph.adjacency.push_back(x + a * (y + 1));
      g.graph.start.push_back(static_cast<int>(g.graph.adjacency.size()));
      g.points.emplace_back(x, y, 0);
    }
  return g;
}

// Positive definite (connection) Laplacian on a graph plus a shift: complex, with random unit phases
// on the edges (Hermitian); real, with unit weights.
template <typename T = Complex>
Sparse<T> laplacian(const AdjacencyGraph& g, double shift, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0, 6.283185307179586);
  std::vector<Eigen::Triplet<T>> trip;
  for (int v = 0; v < g.vertices(); ++v) {
    trip.emplace_back(v, v, T(shift));
    for (int p = g.start[v]; p < g.start[v + 1]; ++p) {
      const int u = g.adjacency[p];
      if (u <= v) continue;
      T r(1);
      if constexpr (std::is_same_v<T, Complex>) r = std::polar(1.0, angle(rng));
      trip.emplace_back(v, v, T(1));
      trip.emplace_back(u, u, T(1));
      trip.emplace_back(u, v, -r);
      trip.emplace_back(v, u, -Eigen::numext::conj(r));
    }
  }
  Sparse<T> A(g.vertices(), g.vertices());
  A.setFromTriplets(trip.begin(), trip.end());
  A.makeCompressed();
  return A;
}

Eigen::VectorXcd randomVector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::VectorXcd b(n);
  for (int i = 0; i < n; ++i) b[i] = Complex(g(rng), g(rng));
  return b;
}

bool isPermutation(std::vector<int> order, int n) {
  if (static_cast<int>(order.size()) != n) return false;
  std::sort(order.begin(), order.end());
  for (int i = 0; i < n; ++i)
    if (order[i] != i) return false;
  return true;
}

TEST(NestedDissection, OrderIsAPermutationWithSmallSeparators) {
  const Grid g = grid(80, 40);
  const int n = g.graph.vertices();
  for (const bool geometric : {false, true}) {
    const OrderingResult r = nestedDissectionOrdering(g.graph, {}, geometric ? &g.points : nullptr);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_TRUE(isPermutation(r.order, n)) << "geometric " << geometric;
    // 3200 vertices, leaves of ≤ 200: at least 3200/200 − 1 splits.
    EXPECT_GE(r.separators, n / 200 - 1);
    // A level of a breadth-first search of an a×b grid has ≤ a + b vertices, and a plane cut's
    // one-sided boundary of a grid part has at most (its width + its height) vertices.
    EXPECT_LE(r.largestSeparator, 80 + 40);
    if (geometric) {
      // The first cut is across the long axis at the median x = 40: its separator (eliminated
      // last) is the column x = 39 or x = 40.
      EXPECT_TRUE(r.order.back() % 80 == 39 || r.order.back() % 80 == 40) << r.order.back();
    }
  }
}

TEST(NestedDissection, DisconnectedAndDegenerateGraphs) {
  // Two grids side by side without edges between them, plus isolated vertices and a clique.
  Grid a = grid(30, 30);
  AdjacencyGraph g = a.graph;
  const int base = g.vertices();
  for (int v = 0; v < a.graph.vertices(); ++v) {
    for (int p = a.graph.start[v]; p < a.graph.start[v + 1]; ++p) g.adjacency.push_back(a.graph.adjacency[p] + base);
    g.start.push_back(static_cast<int>(g.adjacency.size()));
  }
  for (int k = 0; k < 5; ++k) g.start.push_back(static_cast<int>(g.adjacency.size()));  // isolated
  const int cliqueStart = g.vertices();
  for (int i = 0; i < 300; ++i) {
    for (int j = 0; j < 300; ++j)
      if (j != i) g.adjacency.push_back(cliqueStart + j);
    g.start.push_back(static_cast<int>(g.adjacency.size()));
  }
  const OrderingResult r = nestedDissectionOrdering(g);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(isPermutation(r.order, g.vertices()));
  // Malformed input is refused, not read out of bounds.
  AdjacencyGraph bad = grid(4, 4).graph;
  bad.adjacency[3] = 99;
  EXPECT_FALSE(nestedDissectionOrdering(bad).status.ok());
  std::vector<Vec3> wrongCount(3, Vec3::Zero());
  EXPECT_FALSE(nestedDissectionOrdering(grid(4, 4).graph, {}, &wrongCount).status.ok());
}

TEST(NestedDissection, FactorisationSolvesAndReportsItsFill) {
  const Grid g = grid(70, 50);
  const Sparse<Complex> A = laplacian(g.graph, 1e-2, 1);
  const Eigen::VectorXcd b = randomVector(A.rows(), 2);
  CholeskyOptions nd;
  nd.ordering = CholeskyOrdering::NestedDissection;
  for (const bool geometric : {false, true}) {
    SupernodalCholesky<Complex> chol(nd);
    ASSERT_TRUE((geometric ? chol.analyzePattern(A, g.points) : chol.analyzePattern(A)).ok());
    EXPECT_TRUE(chol.nestedDissection());
    ASSERT_TRUE(chol.factorize(A).ok());
    const Eigen::VectorXcd x = chol.solve(b);
    EXPECT_LT((A * x - b).norm() / b.norm(), 1e-10) << "geometric " << geometric;
    // The fill: at least A's lower triangle, at most the panels (which add explicit zeros).
    EXPECT_GE(chol.factorEntries(), (A.nonZeros() + A.rows()) / 2);
    EXPECT_LE(chol.factorEntries(), chol.storedEntries());
    EXPECT_GT(chol.factorFlops(), static_cast<double>(chol.factorEntries()));
  }
  // With minimum degree the reported fill is nnz(L) exactly: Eigen's simplicial LLT orders by the
  // same AMD on the same pattern (our elimination-tree postorder does not change the fill).
  SupernodalCholesky<Complex> amd;
  ASSERT_TRUE(amd.compute(A).ok());
  EXPECT_FALSE(amd.nestedDissection());
  Eigen::SimplicialLLT<Sparse<Complex>> ref(A);
  ASSERT_EQ(ref.info(), Eigen::Success);
  EXPECT_EQ(amd.factorEntries(), ref.matrixL().nestedExpression().nonZeros());
}

// A factorised on 1 and 2 threads: a second thread is used (natively), the solve of b is accurate,
// and both threads' solutions are the same bit for bit (the same sums in the same order).
// splitTop: whether 2 threads split a supernode above the subtrees into halves (not checked if unset).
template <typename T>
void expectTheSameOnTwoThreads(const Sparse<T>& A, const Eigen::Matrix<T, Eigen::Dynamic, 1>& b,
                               std::optional<bool> splitTop = std::nullopt) {
  Eigen::Matrix<T, Eigen::Dynamic, 1> x1;
  for (const int threads : {1, 2}) {
    CholeskyOptions o;
    o.threads = threads;
    SupernodalCholesky<T> chol(o);
    ASSERT_TRUE(chol.compute(A).ok());
#if !MF_HAS_THREADS
    EXPECT_EQ(chol.threadsUsed(), 1);  // the single-threaded wasm build
#else
    EXPECT_EQ(chol.threadsUsed(), threads);
    if (splitTop) EXPECT_EQ(chol.splitSupernodes() > 0, *splitTop && threads == 2) << "threads " << threads;
#endif
    const Eigen::Matrix<T, Eigen::Dynamic, 1> x = chol.solve(b);
    EXPECT_LT((A * x - b).norm() / b.norm(), 1e-10);
    if (threads == 1) x1 = x;
    else EXPECT_EQ((x - x1).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(SupernodalCholeskyThreads, ResultDoesNotDependOnTheThreadCount) {
  // 150×150 grid: about 5e7 multiply-adds, above the threshold for a second thread.
  const Grid g = grid(150, 150);
  const Sparse<Complex> A = laplacian(g.graph, 1e-1, 3);
  expectTheSameOnTwoThreads(A, randomVector(A.rows(), 4));
  // A failing pivot inside a thread's subtree is reported like the serial one.
  Sparse<Complex> bad = A;
  bad.coeffRef(5, 5) = -1.0;
  CholeskyOptions o;
  o.threads = 2;
  SupernodalCholesky<Complex> chol(o);
  const Status s = chol.compute(bad);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("not positive definite"), std::string::npos) << s.message;
}

// A grid whose last unknowns are each coupled to many scattered grid points (as the seam translations
// of a parameterization are): minimum degree puts them in one dense supernode above the subtrees,
// which two threads factorise in halves. The factor is the same as on one thread, bit for bit.
// Here: the side×side grid graph with `coupled` more vertices, each joined to 12 random grid vertices.
AdjacencyGraph gridWithCoupledVertices(int side, int coupled, unsigned seed) {
  const AdjacencyGraph grid2 = grid(side, side).graph;
  const int nGrid = grid2.vertices(), n = nGrid + coupled;
  std::vector<std::vector<int>> adjacent(n);
  for (int v = 0; v < nGrid; ++v) adjacent[v].assign(grid2.adjacency.begin() + grid2.start[v], grid2.adjacency.begin() + grid2.start[v + 1]);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> vertex(0, nGrid - 1);
  for (int c = nGrid; c < n; ++c)
    for (int k = 0; k < 12; ++k) {
      const int v = vertex(rng);
      if (std::find(adjacent[c].begin(), adjacent[c].end(), v) != adjacent[c].end()) continue;
      adjacent[c].push_back(v);
      adjacent[v].push_back(c);
    }
  AdjacencyGraph g;
  for (const auto& a : adjacent) {
    g.adjacency.insert(g.adjacency.end(), a.begin(), a.end());
    g.start.push_back(static_cast<int>(g.adjacency.size()));
  }
  return g;
}

template <typename T>
void checkSplitSupernodes(unsigned seed) {
  const Sparse<T> A = laplacian<T>(gridWithCoupledVertices(60, 400, seed), 0.1, seed);
  expectTheSameOnTwoThreads<T>(A, Eigen::Matrix<T, Eigen::Dynamic, 1>::Random(A.rows()), true);
}

TEST(SupernodalCholeskyThreads, SplitSupernodesGiveTheSerialFactor) {
  checkSplitSupernodes<double>(7);
  checkSplitSupernodes<Complex>(8);
}

}  // namespace
}  // namespace mf
