// optimizeMetric on designs that mix dense linear constraints (double constraints, as --auto curvature
// makes) with the nonlinear curve terms (E_Ac, paper Eq. 6, App. B): regression tests for the start
// (the m part solved exactly given the linear part's anisotropy) and for the projected Newton step
// taken where Newton's matrix has negative curvature. Before both, such designs started from g = I
// and crept: 50 iterations without converging on bunny with curvature + features (S_δ 2770 %), 15
// iterations on spot.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "metric_test_meshes.h"
#include "test_meshes.h"

namespace mf {
namespace {

Geometry geometryOf(const Mesh& mesh) {
  GeometryResult g = computeGeometry(mesh);
  EXPECT_TRUE(g.status.ok()) << g.status.message;
  return g.geometry;
}

void expectNonIncreasing(const std::vector<double>& h) {
  ASSERT_FALSE(h.empty());
  for (size_t i = 1; i < h.size(); ++i) EXPECT_LE(h[i], h[i - 1]) << "energy rose at iteration " << i;
}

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
  const std::string path = test::examplesDir() + "/spot.obj";
  LoadMeshResult lm = loadMeshFromFile(path);
  ASSERT_TRUE(lm.status.ok()) << path << ": " << lm.status.message;
  const Geometry geo = geometryOf(lm.mesh);
  Design design;
  design.autos.curvature = design.autos.features = design.autos.boundary = true;
  const MetricConstraintsResult cr = buildMetricConstraints(lm.mesh, geo, design);
  ASSERT_TRUE(cr.status.ok()) << cr.status.message;
  ASSERT_FALSE(cr.constraints.curves.empty());
  const MetricResult r = optimizeMetric(lm.mesh, geo, cr.constraints);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 10);
  expectNonIncreasing(r.energy_history);
}

}  // namespace
}  // namespace mf
