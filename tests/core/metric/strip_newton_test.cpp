// The strip Newton system of optimizeMetric (MetricNewtonSolver::Strip): the constant linear part off
// the nonlinear terms' faces is factorized once and the strip is solved by a dense Schur complement,
// so a design whose curve terms touch few faces does not refactorize the whole system per iteration.
// Also SupernodalCholesky::solveMany, which forms that Schur complement.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "core/geometry/geometry.h"
#include "core/linalg/supernodal_cholesky.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "metric_test_checks.h"
#include "metric_test_meshes.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::expectNonIncreasing;
using test::DesignedMesh;
using test::geometryOf;
using test::designedExample;

// A 2D grid Laplacian plus a positive diagonal (Hermitian positive definite; for the complex case the
// off-diagonal entries carry a phase, like the metric's transport phases).
template <typename Scalar>
Eigen::SparseMatrix<Scalar> gridMatrix(int n, Scalar offDiagonal) {
  std::vector<Eigen::Triplet<Scalar>> trip;
  auto id = [n](int i, int j) { return j * n + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      trip.emplace_back(id(i, j), id(i, j), Scalar(4.5));
      if (i + 1 < n) {
        trip.emplace_back(id(i + 1, j), id(i, j), offDiagonal);
        trip.emplace_back(id(i, j), id(i + 1, j), Eigen::numext::conj(offDiagonal));
      }
      if (j + 1 < n) {
        trip.emplace_back(id(i, j + 1), id(i, j), offDiagonal);
        trip.emplace_back(id(i, j), id(i, j + 1), Eigen::numext::conj(offDiagonal));
      }
    }
  Eigen::SparseMatrix<Scalar> A(n * n, n * n);
  A.setFromTriplets(trip.begin(), trip.end());
  return A;
}

template <typename Scalar>
void expectSolveManyMatchesSolve(Scalar offDiagonal) {
  const Eigen::SparseMatrix<Scalar> A = gridMatrix<Scalar>(30, offDiagonal);
  SupernodalCholesky<Scalar> L;
  ASSERT_TRUE(L.compute(A).ok());
  using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const Dense B = Dense::Random(A.rows(), 5);
  const Dense X = L.solveMany(B);
  ASSERT_EQ(X.cols(), 5);
  for (int c = 0; c < 5; ++c) {
    const typename SupernodalCholesky<Scalar>::Vector b = B.col(c);
    const auto x = L.solve(b);
    // Same arithmetic up to the order of the sums: the condition number of A is ≤ 8.5 / 0.5 = 17
    // (Gershgorin), so both agree with the exact solution to ~17 · 1e-16 · ‖x‖; 1e-12 leaves margin.
    EXPECT_LE((X.col(c) - x).norm(), 1e-12 * x.norm()) << "column " << c;
    EXPECT_LE((A * X.col(c) - b).norm(), 1e-12 * b.norm()) << "column " << c;
  }
}

TEST(SupernodalCholesky, SolveManyMatchesOneColumnAtATime) {
  expectSolveManyMatchesSolve<double>(-1.0);
  expectSolveManyMatchesSolve<std::complex<double>>(std::polar(1.0, 0.7));
}

// The per-side geodesic κ for Eq. 4 (SizingCurvature::SideGeodesic) and Eq. 7's cosine-law length
// penalty: the two sides of the curve ask for different lengths and the penalty saturates, which
// keeps Newton busy for the iterations these tests need (with the defaults spot converges in 5).
DesignedMesh spotWithCurves() {
  Design d;
  d.autos.features = d.autos.boundary = d.autos.feature_sizing = true;
  MetricConstraintOptions o;
  o.sizing_curvature = SizingCurvature::SideGeodesic;
  DesignedMesh s = designedExample("spot.obj", d, o);
  s.mc.length_penalty = LengthPenalty::CosineLaw;
  return s;
}

// spot with features and Eq. 4 sizing: a short feature curve (about 1 % of the faces carry
// nonlinear terms), many Newton iterations. The old (full) path refactorizes the 3#F system whenever
// the previous factorization stops preconditioning; the strip path makes the same steps with a fixed
// number of sparse factorizations: 2 for the linearized start (z, then m) and 2 for the constant part
// off the strip (m, z), whatever the number of iterations.
TEST(OptimizeMetric, StripNewtonFactorizesTheConstantPartOnceAndReachesTheSameMinimum) {
  const DesignedMesh s = spotWithCurves();
  ASSERT_FALSE(s.mc.curves.empty());
  MetricOptions full, strip;
  full.newton_solver = MetricNewtonSolver::Full;
  strip.newton_solver = MetricNewtonSolver::Strip;
  const MetricResult a = optimizeMetric(s.mesh, s.geo, s.mc, full);
  const MetricResult b = optimizeMetric(s.mesh, s.geo, s.mc, strip);
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  EXPECT_FALSE(a.strip);
  ASSERT_TRUE(b.strip);
  EXPECT_GT(b.strip_faces, 0);
  EXPECT_LT(b.strip_faces * 20, static_cast<int>(s.mesh.n_faces()));
  EXPECT_TRUE(a.converged && b.converged);
  expectNonIncreasing(b.energy_history);
  EXPECT_GE(b.iterations, 6);  // enough iterations for a per-iteration refactorization to show
  EXPECT_EQ(b.factorizations, 4);
  EXPECT_GE(b.strip_factorizations, b.iterations);  // a (dense, strip-sized) one per iteration instead
  EXPECT_GT(a.factorizations, b.factorizations);
  // The same minimum: both stop when a step lowers E by less than energy_tol (relative) and the
  // gradient is small; near a minimum Newton converges quadratically, so each result lies within about
  // that last decrease of the minimum. 10 energy_tol allows for both ends.
  EXPECT_NEAR(b.energy_final, a.energy_final, 10 * full.energy_tol * a.energy_final);
  // Strip is exact (the Schur complement solves the same matrix up to rounding; its shift is on the
  // strip only, ≤ 1e-8 of the mean diagonal elsewhere): the same number of Newton steps here.
  EXPECT_EQ(b.iterations, a.iterations);
}

// Auto picks the strip system for a short curve on a large-enough mesh, and the full one when the
// nonlinear terms cover much of the mesh: a disk of 8 rings with its boundary curve, whose strip (the
// outer ring and its neighbours, ≥ 90 of 384 faces) is more than 1/kStripMinFaceRatio of the faces.
TEST(OptimizeMetric, AutoNewtonSolverPicksTheStripForShortCurves) {
  const DesignedMesh s = spotWithCurves();
  const MetricResult r = optimizeMetric(s.mesh, s.geo, s.mc);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.strip);
  const Mesh disk = test::makeDisk(8);
  const Geometry geo = geometryOf(disk);
  Design d;
  d.autos.boundary = true;
  const MetricConstraintsResult cr = buildMetricConstraints(disk, geo, d);
  ASSERT_TRUE(cr.status.ok());
  const MetricResult c = optimizeMetric(disk, geo, cr.constraints);
  ASSERT_TRUE(c.status.ok()) << c.status.message;
  EXPECT_FALSE(c.strip) << "the disk's boundary strip is a large part of the mesh";
  MetricOptions strip;
  strip.newton_solver = MetricNewtonSolver::Strip;
  const MetricResult f = optimizeMetric(disk, geo, cr.constraints, strip);
  ASSERT_TRUE(f.status.ok()) << f.status.message;
  EXPECT_TRUE(f.strip);
  EXPECT_GT(f.strip_faces * kStripMinFaceRatio, static_cast<int>(disk.n_faces()));
  EXPECT_NEAR(f.energy_final, c.energy_final, 10 * strip.energy_tol * c.energy_final);
}

// The block-Jacobi strip variant (Auto's choice above kDirectMaxFaces faces when data terms cover most
// of the area): no sparse factorization at all, and the same minimum. spot with curvature (a double
// constraint on every face: well conditioned) plus its short feature curve.
TEST(OptimizeMetric, StripJacobiNeedsNoSparseFactorizationAndReachesTheSameMinimum) {
  Design d;
  d.autos.curvature = d.autos.features = d.autos.boundary = true;
  const DesignedMesh s = designedExample("spot.obj", d);
  ASSERT_FALSE(s.mc.curves.empty());
  MetricOptions full, jacobi;
  full.newton_solver = MetricNewtonSolver::Full;
  jacobi.newton_solver = MetricNewtonSolver::StripJacobi;
  const MetricResult a = optimizeMetric(s.mesh, s.geo, s.mc, full);
  const MetricResult b = optimizeMetric(s.mesh, s.geo, s.mc, jacobi);
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  EXPECT_TRUE(b.strip && b.strip_jacobi);
  EXPECT_TRUE(a.converged && b.converged);
  EXPECT_EQ(b.factorizations, 0);
  EXPECT_GT(a.factorizations, 0);
  expectNonIncreasing(b.energy_history);
  EXPECT_TRUE(b.start_from_linearized);
  // Same minimum within the convergence tolerance (see the test above for the 10 energy_tol).
  EXPECT_NEAR(b.energy_final, a.energy_final, 10 * full.energy_tol * a.energy_final);
}

}  // namespace
}  // namespace mf
