// SupernodalCholesky against dense and Eigen's simplicial factorisations.
// Tolerances: Cholesky is backward stable, ‖A x − b‖ ≤ c·n·ε·‖A‖‖x‖ (Higham, Thm 10.4), so for the
// well-conditioned test matrices below (κ ≤ 1e4, n ≤ 2e3) a relative residual of 1e-10 leaves a
// margin of ~10³ over c·n·ε; the forward error against another backward-stable solver is ≤ κ times that.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <complex>
#include <random>
#include <vector>

#include "core/linalg/supernodal_cholesky.h"

namespace mf {
namespace {

using Complex = std::complex<double>;
template <typename T>
using Sparse = Eigen::SparseMatrix<T, Eigen::ColMajor, int>;

// Connection Laplacian of a k×k grid (or k×k×k when dims = 3) with random unit phases on the
// edges and a diagonal shift: Hermitian positive definite, like the field stage's system.
template <typename T>
Sparse<T> gridLaplacian(int k, int dims, double shift, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0, 6.283185307179586);
  const int n = dims == 2 ? k * k : k * k * k;
  std::vector<Eigen::Triplet<T>> trip;
  auto id = [&](int x, int y, int z) { return x + k * (y + k * z); };
  auto edge = [&](int a, int b) {
    T r;
    if constexpr (std::is_same_v<T, Complex>) r = std::polar(1.0, angle(rng));
    else r = T(1);
    trip.emplace_back(a, a, T(1));
    trip.emplace_back(b, b, T(1));
    trip.emplace_back(b, a, -r);
    trip.emplace_back(a, b, -Eigen::numext::conj(r));
  };
  for (int z = 0; z < (dims == 3 ? k : 1); ++z)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x) {
        if (x + 1 < k) edge(id(x, y, z), id(x + 1, y, z));
        if (y + 1 < k) edge(id(x, y, z), id(x, y + 1, z));
        if (dims == 3 && z + 1 < k) edge(id(x, y, z), id(x, y, z + 1));
      }
  for (int i = 0; i < n; ++i) trip.emplace_back(i, i, T(shift));
  Sparse<T> A(n, n);
  A.setFromTriplets(trip.begin(), trip.end());
  A.makeCompressed();
  return A;
}

template <typename T>
Eigen::Matrix<T, Eigen::Dynamic, 1> randomVector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::Matrix<T, Eigen::Dynamic, 1> b(n);
  for (int i = 0; i < n; ++i) {
    if constexpr (std::is_same_v<T, Complex>) b[i] = Complex(g(rng), g(rng));
    else b[i] = g(rng);
  }
  return b;
}

template <typename T>
double relativeResidual(const Sparse<T>& A, const Eigen::Matrix<T, Eigen::Dynamic, 1>& x,
                        const Eigen::Matrix<T, Eigen::Dynamic, 1>& b) {
  const Sparse<T> full = A;  // A is stored full in these tests
  return (full * x - b).norm() / b.norm();
}

TEST(SupernodalCholesky, ComplexGridMatchesSimplicialLDLT) {
  const Sparse<Complex> A = gridLaplacian<Complex>(45, 2, 1e-2, 1);
  const auto b = randomVector<Complex>(A.rows(), 2);
  SupernodalCholesky<Complex> chol;
  ASSERT_TRUE(chol.compute(A).ok());
  EXPECT_LT(chol.supernodes(), A.rows());  // columns were grouped
  const auto x = chol.solve(b);
  EXPECT_LT(relativeResidual(A, x, b), 1e-10);
  Eigen::SimplicialLDLT<Sparse<Complex>> ref(A);
  ASSERT_EQ(ref.info(), Eigen::Success);
  const auto xr = ref.solve(b);
  EXPECT_LT((x - xr).norm() / xr.norm(), 1e-9);  // κ ≈ 8/1e-2 times the residual bound
}

TEST(SupernodalCholesky, Real3dGridHasLargeSupernodesAndSolves) {
  const Sparse<double> A = gridLaplacian<double>(12, 3, 1e-1, 3);
  const auto b = randomVector<double>(A.rows(), 4);
  SupernodalCholesky<double> chol;
  ASSERT_TRUE(chol.compute(A).ok());
  const auto x = chol.solve(b);
  EXPECT_LT(relativeResidual(A, x, b), 1e-10);
  // Columns are grouped, and the relaxed supernodes cost little: every merge keeps explicit zeros
  // below 30% of the merged panel, so the panels hold at most 1/0.7 times the true factor entries
  // (nnz(L) with the same AMD ordering, as Eigen's simplicial factorisation computes it).
  EXPECT_LT(chol.supernodes(), A.rows() / 1.5);
  Eigen::SimplicialLLT<Sparse<double>> ref(A);
  const double trueEntries = double(ref.matrixL().nestedExpression().nonZeros());
  EXPECT_LE(double(chol.storedEntries()), trueEntries / 0.7);
}

TEST(SupernodalCholesky, DenseRandomSpdMatchesDenseLLT) {
  // Random sparse B; A = BᵀB + I is SPD with κ ≤ 1 + ‖B‖², here a few hundred.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 299);
  const int n = 300;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < 3 * n; ++k) B(pick(rng), pick(rng)) = u(rng);
  const Eigen::MatrixXd Ad = B.transpose() * B + Eigen::MatrixXd::Identity(n, n);
  const Sparse<double> A = Ad.sparseView();
  const auto b = randomVector<double>(n, 6);
  SupernodalCholesky<double> chol;
  ASSERT_TRUE(chol.compute(A).ok());
  const Eigen::VectorXd x = chol.solve(b);
  const Eigen::VectorXd xd = Ad.llt().solve(b);
  EXPECT_LT((x - xd).norm() / xd.norm(), 1e-10);
}

TEST(SupernodalCholesky, ReadsOnlyTheLowerTriangle) {
  const Sparse<Complex> A = gridLaplacian<Complex>(20, 2, 1e-1, 7);
  const Sparse<Complex> lower = A.triangularView<Eigen::Lower>();
  const auto b = randomVector<Complex>(A.rows(), 8);
  SupernodalCholesky<Complex> full, low;
  ASSERT_TRUE(full.compute(A).ok());
  ASSERT_TRUE(low.compute(lower).ok());
  EXPECT_LT((full.solve(b) - low.solve(b)).norm() / b.norm(), 1e-12);
  EXPECT_LT(relativeResidual(A, low.solve(b), b), 1e-10);
}

TEST(SupernodalCholesky, RefactorisesNewValuesOnTheSamePattern) {
  Sparse<double> A = gridLaplacian<double>(30, 2, 1e-1, 9);
  SupernodalCholesky<double> chol;
  ASSERT_TRUE(chol.analyzePattern(A).ok());
  for (double shift : {0.1, 1.0, 10.0}) {
    Sparse<double> As = A;
    for (int i = 0; i < As.rows(); ++i) As.coeffRef(i, i) += shift;
    ASSERT_TRUE(chol.factorize(As).ok());
    const auto b = randomVector<double>(A.rows(), 10);
    EXPECT_LT(relativeResidual(As, chol.solve(b), b), 1e-10) << "shift " << shift;
  }
}

// A refactorisation after a local change of A computes only the supernodes the change reaches (its
// panels and their ancestors), and the factor is bitwise the one of a whole factorisation: here a few
// diagonal entries in one corner of a grid change (as a stiffening round changes a few faces), on 1
// and 2 threads, real and complex. A change everywhere computes everything; so does the first
// factorisation after a failed one.
template <typename T>
void checkLocalRefactorisation() {
  const Sparse<T> A = gridLaplacian<T>(70, 2, 1e-1, 21);
  Sparse<T> B = A;
  for (int i : {0, 1, 70, 71, 140}) B.coeffRef(i, i) += T(3);
  const auto b = randomVector<T>(A.rows(), 22);
  for (const int threads : {1, 2}) {
    CholeskyOptions o;
    o.threads = threads;
    SupernodalCholesky<T> kept(o), fresh(o);
    ASSERT_TRUE(kept.compute(A).ok());
    ASSERT_EQ(kept.refactorizedSupernodes(), kept.supernodes());
    ASSERT_TRUE(kept.factorize(B).ok());
    EXPECT_GT(kept.refactorizedSupernodes(), 0);
    EXPECT_LT(kept.refactorizedSupernodes(), kept.supernodes() / 2) << "a corner's change reaches a few paths to the root";
    ASSERT_TRUE(fresh.compute(B).ok());
    const auto x = kept.solve(b), y = fresh.solve(b);
    EXPECT_LT(relativeResidual(B, x, b), 1e-10);
    EXPECT_EQ((x - y).cwiseAbs().maxCoeff(), 0.0) << "threads " << threads;
    // Back to A: the same supernodes change back.
    ASSERT_TRUE(kept.factorize(A).ok());
    EXPECT_LT(kept.refactorizedSupernodes(), kept.supernodes() / 2);
    ASSERT_TRUE(fresh.compute(A).ok());
    EXPECT_EQ((kept.solve(b) - fresh.solve(b)).cwiseAbs().maxCoeff(), 0.0);
    // Every value changed: the whole factor.
    const Sparse<T> C = A * T(2);
    ASSERT_TRUE(kept.factorize(C).ok());
    EXPECT_EQ(kept.refactorizedSupernodes(), kept.supernodes());
    // A failed factorisation leaves no factor to build on: the next one computes everything.
    Sparse<T> bad = B;
    bad.coeffRef(4899, 4899) = T(-100);
    EXPECT_FALSE(kept.factorize(bad).ok());
    ASSERT_TRUE(kept.factorize(B).ok());
    EXPECT_EQ(kept.refactorizedSupernodes(), kept.supernodes());
    ASSERT_TRUE(fresh.compute(B).ok());
    EXPECT_EQ((kept.solve(b) - fresh.solve(b)).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(SupernodalCholesky, LocalChangeRefactorisesOnlyWhatItReaches) {
  checkLocalRefactorisation<double>();
  checkLocalRefactorisation<Complex>();
}

TEST(SupernodalCholesky, DisconnectedBlocksAndDiagonal) {
  std::vector<Eigen::Triplet<double>> trip;
  const int n = 50;
  for (int i = 0; i < n; ++i) trip.emplace_back(i, i, 2.0 + i);  // diagonal part
  Sparse<double> D(n, n);
  D.setFromTriplets(trip.begin(), trip.end());
  SupernodalCholesky<double> chol;
  ASSERT_TRUE(chol.compute(D).ok());
  const auto b = randomVector<double>(n, 11);
  const Eigen::VectorXd x = chol.solve(b);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], b[i] / (2.0 + i), 1e-15 * std::abs(b[i]));
  Sparse<double> E(0, 0);
  ASSERT_TRUE(chol.compute(E).ok());
  EXPECT_EQ(chol.solve(Eigen::VectorXd(0)).size(), 0);
}

TEST(SupernodalCholesky, IndefiniteMatrixIsRefusedNotSolved) {
  Sparse<double> A = gridLaplacian<double>(10, 2, 1e-1, 12);
  A.coeffRef(37, 37) = -5;  // one negative diagonal entry: not positive definite
  SupernodalCholesky<double> chol;
  const Status s = chol.compute(A);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("not positive definite"), std::string::npos) << s.message;
  EXPECT_FALSE(chol.factorized());
  EXPECT_FALSE(chol.solve(randomVector<double>(A.rows(), 13)).allFinite());
}

TEST(SupernodalCholesky, BothDenseKernelPathsSolve) {
  // wide_kernels off runs the baseline build's dense kernels even on an AVX2 machine; on it the
  // default runs AVX2 + FMA (dense_kernels.h). Both are backward stable, so each residual is within
  // the bound above, and the two solutions differ by at most κ (≈ 8/1e-2 here) times it.
  const Sparse<Complex> A = gridLaplacian<Complex>(40, 2, 1e-2, 21);
  const Sparse<double> R = gridLaplacian<double>(9, 3, 1e-1, 22);
  const auto b = randomVector<Complex>(A.rows(), 23);
  const auto br = randomVector<double>(R.rows(), 24);
  CholeskyOptions baseline;
  baseline.wide_kernels = false;
  SupernodalCholesky<Complex> wide, base(baseline);
  SupernodalCholesky<double> wideReal, baseReal(baseline);
  ASSERT_TRUE(wide.compute(A).ok());
  ASSERT_TRUE(base.compute(A).ok());
  ASSERT_TRUE(wideReal.compute(R).ok());
  ASSERT_TRUE(baseReal.compute(R).ok());
  const auto x = wide.solve(b), xb = base.solve(b);
  EXPECT_LT(relativeResidual(A, x, b), 1e-10);
  EXPECT_LT(relativeResidual(A, xb, b), 1e-10);
  EXPECT_LT((x - xb).norm() / x.norm(), 1e-9);
  const auto y = wideReal.solve(br), yb = baseReal.solve(br);
  EXPECT_LT(relativeResidual(R, y, br), 1e-10);
  EXPECT_LT(relativeResidual(R, yb, br), 1e-10);
  EXPECT_LT((y - yb).norm() / y.norm(), 1e-9);
}

TEST(SupernodalCholesky, OtherPatternIsRefused) {
  const Sparse<double> A = gridLaplacian<double>(10, 2, 1e-1, 14);
  const Sparse<double> B = gridLaplacian<double>(11, 2, 1e-1, 14);
  SupernodalCholesky<double> chol;
  ASSERT_TRUE(chol.analyzePattern(A).ok());
  EXPECT_FALSE(chol.factorize(B).ok());
  EXPECT_FALSE(SupernodalCholesky<double>().factorize(A).ok());  // not analysed
}

// Sparse right-hand sides (unit vectors, as the parameterization's trial roundings solve): the forward
// solve skips the supernodes whose part of the right-hand side is still zero. The skipped work is
// exactly zero, so the solution must solve the system like a dense right-hand side's (residual at
// the backward-stable level; κ ≤ 8.05/0.05 here) and solveMany must agree with solve column by column.
TEST(SupernodalCholesky, UnitRightHandSidesSolveExactly) {
  const Sparse<double> A = gridLaplacian<double>(40, 2, 5e-2, 21);
  SupernodalCholesky<double> chol;
  ASSERT_TRUE(chol.compute(A).ok());
  const int n = static_cast<int>(A.rows());
  const std::vector<int> picks{0, 1, n / 3, n / 2, n - 1};
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, static_cast<int>(picks.size()));
  for (std::size_t c = 0; c < picks.size(); ++c) E(picks[c], c) = 1;
  const Eigen::MatrixXd X = chol.solveMany(E);
  for (std::size_t c = 0; c < picks.size(); ++c) {
    const Eigen::VectorXd e = E.col(c);
    const Eigen::VectorXd x = chol.solve(e);
    EXPECT_LT(relativeResidual(A, x, e), 1e-12) << "unit vector " << picks[c];
    EXPECT_LT(relativeResidual(A, Eigen::VectorXd(X.col(c)), e), 1e-12) << "unit vector " << picks[c];
    EXPECT_LE((X.col(c) - x).norm(), 1e-12 * x.norm()) << "unit vector " << picks[c];
    EXPECT_GT(x[picks[c]], 0);  // a diagonal entry of A⁻¹ (SPD)
  }
  EXPECT_EQ(chol.solve(Eigen::VectorXd::Zero(n)).norm(), 0.0);  // every supernode skipped
}

// The halves of solveMany (the parameterization's low-rank re-solves use them): backwardMany after
// forwardMany is solveMany bitwise (the same operations in the same order), and the forward halves
// of two columns give their A⁻¹ inner product, (L⁻¹Πb)ᵀ(L⁻¹Πc) = bᵀ A⁻¹ c — to the solves' rounding,
// ~κ·1e-16 relative with κ ≤ 8.05/0.05 here. A unit column's forward half is zero on the pivots
// before its own (L⁻¹ is lower triangular).
TEST(SupernodalCholesky, ForwardAndBackwardHalvesComposeToTheSolve) {
  const Sparse<double> A = gridLaplacian<double>(30, 2, 5e-2, 17);
  SupernodalCholesky<double> chol;
  ASSERT_TRUE(chol.compute(A).ok());
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, 3);
  B(n / 4, 0) = 1;
  B(n / 2, 1) = 1;
  B(n - 3, 1) = -0.5;
  for (int i = 0; i < n; ++i) B(i, 2) = std::sin(0.1 * i);
  const Eigen::MatrixXd F = chol.forwardMany(B);
  const Eigen::MatrixXd X = chol.backwardMany(F);
  const Eigen::MatrixXd Y = chol.solveMany(B);
  EXPECT_EQ((X - Y).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::MatrixXd gram = F.transpose() * F, inner = B.transpose() * Y;
  EXPECT_LT((gram - inner).norm(), 1e-12 * inner.norm());
  int zerosBefore = 0;
  for (int k = 0; k < n; ++k) zerosBefore += F(k, 0) == 0.0;
  EXPECT_GT(zerosBefore, 0);
}

}  // namespace
}  // namespace mf
