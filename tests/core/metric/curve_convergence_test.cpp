// optimizeMetric on designs that mix dense linear constraints (double constraints, as --auto curvature
// makes) with the nonlinear curve terms (E_Ac, paper Eq. 6, App. B): regression tests for the start
// (the m part solved exactly given the linear part's anisotropy) and for the projected Newton step
// taken where Newton's matrix has negative curvature. Before both, such designs started from g = I
// and crept: 50 iterations without converging on bunny with curvature + features (S_δ 2770 %), 15
// iterations on spot.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "metric_test_checks.h"
#include "metric_test_meshes.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::geometryOf;
using test::expectNonIncreasing;

// Unit disk, every face asking for a frame of lengths 0.01 and 0.02 (so ln dᵀgd ≈ 8–9, far from the
// g = I start), plus the boundary circle's A_c terms (r = κ = 1): the mix that --auto
// curvature,boundary gives on a real mesh, where the stiff curve terms (weights ∝ 1/h_n²) sit on top
// of large log-sizes.
Design smallFramesWithBoundary(const Mesh& mesh) {
  Design design;
  design.autos.boundary = true;
  for (int t = 0; t < static_cast<int>(mesh.n_faces()); ++t)
    design.frames.push_back({t, Vec3(1, 0, 0), Vec3(0, 1, 0), 0.01, 0.02, 1});
  return design;
}

TEST(CurveConvergence, SmallFramesWithBoundaryCurveConverge) {
  const Mesh mesh = test::makeDisk(8);
  const Geometry geo = geometryOf(mesh);
  const MetricConstraintsResult cr = buildMetricConstraints(mesh, geo, smallFramesWithBoundary(mesh));
  ASSERT_TRUE(cr.status.ok()) << cr.status.message;
  ASSERT_FALSE(cr.constraints.curves.empty());
  const MetricResult r = optimizeMetric(mesh, geo, cr.constraints);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.linear);
  EXPECT_TRUE(r.start_from_linearized);
  expectNonIncreasing(r.energy_history);
  EXPECT_LE(r.gradient_final, 1e-3 * r.gradient_initial);
  // The frames are consistent with each other and the disk is flat, so the sizes are met up to what
  // the boundary's rate term pulls away: 2r h_n ≈ 2/8 in ln dᵀgd across the rim faces, i.e. at most
  // e^{1/8} − 1 ≈ 13 % in length there, less on average over all faces.
  EXPECT_LT(r.size_deviation_pct, 13.0);
}

TEST(CurveConvergence, LinearizedStartIsBelowTheZeroStartAndBothReachTheSameMinimum) {
  // The start changes only where Newton begins: from the warm start g = I (which skips the
  // linearized start) the same design reaches the same energy, within the convergence test's
  // relative energy tolerance (1e-9 per step, so a few 1e-9 apart), only slower.
  const Mesh mesh = test::makeDisk(6);
  const Geometry geo = geometryOf(mesh);
  const MetricConstraintsResult cr = buildMetricConstraints(mesh, geo, smallFramesWithBoundary(mesh));
  ASSERT_TRUE(cr.status.ok()) << cr.status.message;
  const MetricResult fromStart = optimizeMetric(mesh, geo, cr.constraints);
  ASSERT_TRUE(fromStart.status.ok()) << fromStart.status.message;
  Metric identity;
  identity.logG.assign(mesh.n_faces(), Mat2::Zero());
  MetricOptions many;
  many.max_iterations = 400;
  const MetricResult fromIdentity = optimizeMetric(mesh, geo, cr.constraints, many, {}, &identity);
  ASSERT_TRUE(fromIdentity.converged) << fromIdentity.status.message;
  EXPECT_FALSE(fromIdentity.start_from_linearized);
  EXPECT_TRUE(fromStart.start_from_linearized);
  EXPECT_NEAR(fromStart.energy_final, fromIdentity.energy_final, 1e-6 * fromIdentity.energy_final);
  EXPECT_LE(fromStart.iterations, fromIdentity.iterations);
}

TEST(CurveConvergence, SpotWithCurvatureFeaturesAndBoundaryConvergesInFewIterations) {
  // spot (examples, 5856 faces) with the CLI's quads design: converged in 15 iterations from g = I
  // before; from the linearized start a Newton method needs only its local phase. Bound: 10.
  Design design;
  design.autos.curvature = design.autos.features = design.autos.boundary = true;
  const test::DesignedMesh s = test::designedExample("spot.obj", design);
  ASSERT_FALSE(s.mc.curves.empty());
  const MetricResult r = optimizeMetric(s.mesh, s.geo, s.mc);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 10);
  expectNonIncreasing(r.energy_history);
}

// Closed cylinder of radius 1 and height H: nθ vertices per ring, nz bands on the side, caps of rings
// k/K (K = kc) of nθ vertices each around a centre vertex. The two rims are 90° features of geodesic
// curvature 1 (circles), like fandisk's curved feature lines.
Mesh makeCappedCylinder(int nTheta, int nz, int kc, double H) {
  Mesh m;
  auto ring = [&](double r, double z) {
    std::vector<Mesh::VertexHandle> v;
    for (int i = 0; i < nTheta; ++i) {
      const double a = 2 * kPi * i / nTheta;
      v.push_back(m.add_vertex(Mesh::Point(r * std::cos(a), r * std::sin(a), z)));
    }
    return v;
  };
  auto band = [&](const std::vector<Mesh::VertexHandle>& lo, const std::vector<Mesh::VertexHandle>& hi) {
    for (int i = 0; i < nTheta; ++i) {
      const int j = (i + 1) % nTheta;
      m.add_face(lo[i], lo[j], hi[j]);
      m.add_face(lo[i], hi[j], hi[i]);
    }
  };
  std::vector<std::vector<Mesh::VertexHandle>> side;
  for (int k = 0; k <= nz; ++k) side.push_back(ring(1, H * k / nz));
  for (int k = 0; k < nz; ++k) band(side[k], side[k + 1]);
  // Top cap: rings from the rim inwards, then a fan; bottom cap the same with the orientation reversed.
  for (int top = 0; top < 2; ++top) {
    const double z = top ? H : 0;
    std::vector<Mesh::VertexHandle> outer = top ? side[nz] : side[0];
    for (int k = kc - 1; k >= 1; --k) {
      std::vector<Mesh::VertexHandle> inner = ring(double(k) / kc, z);
      if (top) band(outer, inner);
      else band(inner, outer);
      outer = inner;
    }
    const auto c = m.add_vertex(Mesh::Point(0, 0, z));
    for (int i = 0; i < nTheta; ++i) {
      const int j = (i + 1) % nTheta;
      if (top) m.add_face(outer[i], outer[j], c);
      else m.add_face(outer[j], outer[i], c);
    }
  }
  return m;
}

// Fig. 8's kind of design (feature curves plus two brush regions of uniform scale s = 2 and s = 0.5,
// nothing else) on a small CAD-like part: a closed cylinder, whose two rims are curved 90° features,
// with the two brushes by the rims. Two properties: few iterations, and the same minimum as a long run
// with a convergence test 1000× tighter. (On fandisk the same kind of design takes 41 iterations, 35 of
// them creeping; this small part does not reproduce that: 6 iterations, 7 for the long run, on 48×12
// to 96×20 rings. It guards the convergence test and the monotone descent, not the creeping.)
TEST(CurveConvergence, FeaturesWithTwoBrushScalesConvergeFastToTheLongRunMinimum) {
  const Mesh mesh = makeCappedCylinder(48, 12, 6, 1.5);
  const Geometry geo = geometryOf(mesh);
  Design design;
  design.autos.features = true;
  ScaleConstraint big, small;
  big.s = 2;
  small.s = 0.5;
  for (int t = 0; t < static_cast<int>(mesh.n_faces()); ++t) {
    const Vec3 c = geo.centroid[t];
    // A brush on the side by the top rim and one on the bottom cap by its rim, on opposite sides.
    if (c.x() > 0.3 && c.z() > 0.8 && c.z() < 1.45 && std::hypot(c.x(), c.y()) > 0.99) big.faces.push_back(t);
    if (c.x() < -0.3 && c.z() < 1e-9 && std::hypot(c.x(), c.y()) > 0.5) small.faces.push_back(t);
  }
  design.scales = {big, small};
  const MetricConstraintsResult cr = buildMetricConstraints(mesh, geo, design);
  ASSERT_TRUE(cr.status.ok()) << cr.status.message;
  ASSERT_FALSE(cr.constraints.curves.empty());
  const MetricResult r = optimizeMetric(mesh, geo, cr.constraints);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.converged);
  expectNonIncreasing(r.energy_history);
  MetricOptions tight;
  tight.energy_tol = 1e-12;
  tight.gradient_tol = 1e-9;
  tight.max_iterations = 400;
  const MetricResult longRun = optimizeMetric(mesh, geo, cr.constraints, tight);
  ASSERT_TRUE(longRun.converged) << longRun.status.message;
  std::printf("cylinder, features + two brush scales: %d iterations (%d factorizations), long run %d; E %.12g vs %.12g\n",
              r.iterations, r.factorizations, longRun.iterations, r.energy_final, longRun.energy_final);
  EXPECT_LE(r.iterations, 12);
  // Same minimum: at convergence the relative decrease per step is below energy_tol = 1e-9 with the
  // gradient at 1e-6 of its start, so E − E* ≲ a few 1e-9 E (Newton's local rate); 1e-7 relative leaves
  // room for the finite-difference Hessian's O(1e-8) error in the last steps.
  EXPECT_NEAR(r.energy_final, longRun.energy_final, 1e-7 * longRun.energy_final);
}

}  // namespace
}  // namespace mf

namespace mf {
namespace {

// fandisk's kind of design (features + Eq. 4 sizing: single lengths P and curve terms A_c on the strip
// faces) on spot: the Newton matrices are assembled on a fixed pattern (values copied and added in
// place) and an earlier factorization that failed twice in a row as CG preconditioner is probed only
// every kFrozenProbeInterval iterations. Neither may change the minimum: the result equals a long run
// with a 1000× tighter convergence test to 1e-7 relative (the same bound and reasoning as the
// cylinder's test above), and the descent stays monotone. Every thrown-away CG run stopped at the cap,
// so the discarded count is a multiple of it, and it is part of cg_iterations.
TEST(CurveConvergence, FeaturesAndSizingOnSpotReachTheLongRunMinimum) {
  Design design;
  design.autos.features = design.autos.feature_sizing = true;
  const test::DesignedMesh s = test::designedExample("spot.obj", design);
  if (s.mc.curves.empty() || s.mc.lengths.empty())
    GTEST_FAIL() << "spot has no feature curves at the default angle: the design tests nothing";
  const MetricResult r = optimizeMetric(s.mesh, s.geo, s.mc);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.linear);
  test::expectNonIncreasing(r.energy_history);
  EXPECT_EQ(r.cg_iterations_discarded % kFrozenCgIterations, 0);
  EXPECT_LE(r.cg_iterations_discarded, r.cg_iterations);
  MetricOptions tight;
  tight.energy_tol = 1e-12;
  tight.gradient_tol = 1e-9;
  tight.max_iterations = 400;
  const MetricResult longRun = optimizeMetric(s.mesh, s.geo, s.mc, tight);
  ASSERT_TRUE(longRun.converged) << longRun.status.message;
  std::printf("spot, features + sizing: %d iterations, %d factorizations, %d CG (%d discarded); long run %d; E %.12g vs %.12g\n",
              r.iterations, r.factorizations, r.cg_iterations, r.cg_iterations_discarded, longRun.iterations,
              r.energy_final, longRun.energy_final);
  EXPECT_NEAR(r.energy_final, longRun.energy_final, 1e-7 * longRun.energy_final);
}

}  // namespace
}  // namespace mf
