// Eq. 4's feature sizing (metric_constraints.h, SizingCurvature) and the single-length penalty
// (LengthPenalty): the targets and what the metric solve makes of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <map>
#include <utility>
#include <vector>

#include "core/design/design.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "mesh_builders.h"
#include "metric/metric_test_checks.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::cappedCylinder;
using test::geometryOf;
using test::planarGrid;

// Eq. 4 with the clamp, as metric_constraints.cpp applies it.
double eq4(double kappa, double eps, double sMin, double sMax) {
  const double inner = eps * (2 / std::abs(kappa) - eps);
  return std::clamp(inner > 0 ? 2 * std::sqrt(inner) : sMin, sMin, sMax);
}

struct RimSizing {
  Mesh mesh;
  Geometry geo;
  MetricConstraints mc;
  double expected = 0;  // Eq. 4 for the rims' discrete curvature
};

// A capped cylinder's two rims are sharp circles of radius R sampled by N equal chords: the
// polyline turns by 2π/N in space at every joint over an arc share 2R sin(π/N), so the chord
// curvature is κ = (π/N) / (R sin(π/N)) along the whole rim, seen from either side — while the
// geodesic curvature is ≈ 1/R in the cap and 0 in the cylinder (a rim circle is a geodesic of it).
RimSizing rimSizing(SizingCurvature kind) {
  constexpr double R = 1, H = 2;
  constexpr int N = 64;
  RimSizing s;
  s.mesh = cappedCylinder(R, H, N, 8);
  s.geo = geometryOf(s.mesh);
  Design d;
  d.autos.features = d.autos.feature_sizing = true;
  MetricConstraintOptions o;
  o.sizing_curvature = kind;
  const MetricConstraintsResult cr = buildMetricConstraints(s.mesh, s.geo, d, o);
  EXPECT_TRUE(cr.status.ok()) << cr.status.message;
  s.mc = cr.constraints;
  const double diag = s.geo.bboxDiagonal;
  const double kappa = (kPi / N) / (R * std::sin(kPi / N));
  s.expected = eq4(kappa, d.autos.epsilon_rel * diag, kDefaultSMinRel * diag, kDefaultSMaxRel * diag);
  return s;
}

// Both sides of every rim edge ask for the chord–sagitta length of the rim circle: one value, the
// same on the cap and on the cylinder (the old per-side geodesic κ gave the cylinder side s_max).
TEST(FeatureSizing, ChordCurvatureGivesBothSidesOfACreaseTheRimCirclesLength) {
  const RimSizing s = rimSizing(SizingCurvature::Chord);
  ASSERT_EQ(s.mc.lengths.size(), 4u * 64u);  // two rims of 64 edges, two sides each
  const double sMax = kDefaultSMaxRel * s.geo.bboxDiagonal;
  ASSERT_LT(s.expected, 0.5 * sMax);  // the test means something: the target is not the clamp
  for (const LengthConstraint& l : s.mc.lengths) EXPECT_NEAR(l.l, s.expected, 1e-12 * s.expected) << l.source;
}

// What the solve makes of it: with one target per rim, constant along it, a metric meets every
// length (uniform along the cylinder, varying radially in the caps for their A_c rate ½∂_n ln|d|²_g
// = 1/R), and the solve finds it (measured S_δ < 0.001 %; the bound leaves room for the tolerances).
// The per-side targets (s_max on the cylinder side, 3.3× the cap side's, while E_Ac's continuity
// asks the two to agree) left S_δ = 35.6 % (cosine-law penalty; 42.9 % with the log one).
TEST(FeatureSizing, ChordCurvatureMeetsTheRimLengths) {
  const RimSizing s = rimSizing(SizingCurvature::Chord);
  const MetricResult r = optimizeMetric(s.mesh, s.geo, s.mc);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.size_deviation_pct, 0.1);
}

// A flat grid where every face asks for a uniform scale s and a length l along x (both with weight
// 0.01 over the whole area): the uniform metric has no smoothness cost, so the optimum is the
// per-face one. With 𝔤 = diag(a, b) in (x, y) and the log penalty r = ½(a + 2 ln l), the scale term
// (a + 2 ln s)² + (b + 2 ln s)² and r² give b = −2 ln s and a = −2(ln s + ¼ ln l)/1.25, i.e. the
// length along x l_g = e^{−a/2} = s^0.8 l^0.2 (the metric is too short along x: Hybrid is the log
// there too). Eq. 7's cosine-law P is bounded by ln 2 where the metric is too large along d, so its
// pull there is c/(Q + c) ≈ 3 % of the log's and l_g stays near s.
TEST(FeatureSizing, LogAndHybridLengthPenaltiesDoNotSaturate) {
  const Mesh mesh = planarGrid(1, 1, 6, 6);
  const Geometry geo = geometryOf(mesh);
  constexpr double s = 0.05, l = 0.5;
  Design d;
  ScaleConstraint sc;
  sc.s = s;
  for (int t = 0; t < static_cast<int>(mesh.n_faces()); ++t) {
    sc.faces.push_back(t);
    DirectionPrimitive dp;
    dp.face = t;
    dp.direction = Vec3(1, 0, 0);
    dp.length = l;
    d.directions.push_back(dp);
  }
  d.scales.push_back(sc);
  const MetricConstraintsResult cr = buildMetricConstraints(mesh, geo, d);
  ASSERT_TRUE(cr.status.ok()) << cr.status.message;
  const double expected = std::pow(s, 0.8) * std::pow(l, 0.2);
  for (LengthPenalty penalty : {LengthPenalty::Log, LengthPenalty::Hybrid, LengthPenalty::CosineLaw}) {
    MetricConstraints mc = cr.constraints;
    mc.length_penalty = penalty;
    const MetricResult r = optimizeMetric(mesh, geo, mc);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    double worst = 0;
    for (const LengthConstraint& c : mc.lengths) {
      const double lg = 1 / std::sqrt(c.d.dot(expSym(r.metric.logG[c.face]) * c.d));
      worst = std::max(worst, std::abs(lg - expected) / expected);
    }
    if (penalty != LengthPenalty::CosineLaw) EXPECT_LT(worst, 1e-4);  // Hybrid: the too-short side is the log
    else EXPECT_GT(worst, 0.2);  // the saturated penalty leaves l_g near s = 0.05, not 0.079
  }
}

// Eq. 7's P where it saturates: fandisk with features + Eq. 4 sizing, whose straight feature edges
// next to curved ones are pulled 2–4× short (P² is concave there), so the late steps are projected
// ones, whose model is stiffer than the energy. Trying an accepted full step doubled
// (MetricOptions::extrapolate_projected) converges (16 iterations measured); the plain line search
// in as many iterations is still far from the minimum (it crept on for 50 without converging).
// Without ../shared/meshes: the grid above, where both reach the same minimum.
TEST(FeatureSizing, ExtrapolatedProjectedStepsConvergeWhereThePenaltySaturates) {
  const std::string shared = test::sharedMeshesDir();
  const std::string path = shared + "/fandisk.off";
  MetricOptions with, without;
  without.extrapolate_projected = false;
  if (!shared.empty() && std::filesystem::exists(path)) {
    LoadMeshResult lm = loadMeshFromFile(path);
    ASSERT_TRUE(lm.status.ok()) << lm.status.message;
    const Geometry geo = geometryOf(lm.mesh);
    Design d;
    d.autos.features = d.autos.feature_sizing = true;
    const MetricConstraintsResult cr = buildMetricConstraints(lm.mesh, geo, d);
    ASSERT_TRUE(cr.status.ok()) << cr.status.message;
    ASSERT_EQ(cr.constraints.length_penalty, LengthPenalty::CosineLaw);
    const MetricResult a = optimizeMetric(lm.mesh, geo, cr.constraints, with);
    ASSERT_TRUE(a.status.ok()) << a.status.message;
    EXPECT_TRUE(a.converged);
    test::expectNonIncreasing(a.energy_history);
    without.max_iterations = a.iterations;
    const MetricResult b = optimizeMetric(lm.mesh, geo, cr.constraints, without);
    EXPECT_FALSE(b.converged);
    // Its last steps lowered E by ~1e-5 relative each: the gap to the minimum is many energy_tol.
    EXPECT_GT(b.energy_final - a.energy_final, 1e3 * with.energy_tol * a.energy_final);
    std::printf("[fandisk] %d iterations, E %.9g; without extrapolation E %.9g\n", a.iterations, a.energy_final,
                b.energy_final);
    return;
  }
  const Mesh mesh = planarGrid(1, 1, 6, 6);
  const Geometry geo = geometryOf(mesh);
  Design d;
  ScaleConstraint sc;
  sc.s = 0.05;
  for (int t = 0; t < static_cast<int>(mesh.n_faces()); ++t) {
    sc.faces.push_back(t);
    DirectionPrimitive dp;
    dp.face = t;
    dp.direction = Vec3(1, 0, 0);
    dp.length = 0.5;
    d.directions.push_back(dp);
  }
  d.scales.push_back(sc);
  const MetricConstraintsResult cr = buildMetricConstraints(mesh, geo, d);
  ASSERT_TRUE(cr.status.ok()) << cr.status.message;
  const MetricResult a = optimizeMetric(mesh, geo, cr.constraints, with);
  const MetricResult b = optimizeMetric(mesh, geo, cr.constraints, without);
  ASSERT_TRUE(a.status.ok() && b.status.ok());
  EXPECT_NEAR(a.energy_final, b.energy_final, 10 * with.energy_tol * b.energy_final);
}

}  // namespace
}  // namespace mf
