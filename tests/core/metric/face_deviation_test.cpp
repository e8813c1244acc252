// MetricResult's per-face deviations (face_size_deviation_pct, face_angle_deviation_deg): the
// largest deviation of any constraint on a face (Table 1's S_δ / θ_δ per constraint), NaN elsewhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/geometry/geometry.h"
#include "core/metric/metric.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "metric_test_checks.h"
#include "metric_test_meshes.h"

namespace mf {
namespace {

using test::geometryOf;

TEST(FaceDeviation, ConsistentConstraintsGiveZeroOnTheirFacesAndNaNElsewhere) {
  // A constant world metric g_w meets every constraint and has zero smoothness energy, so it is the
  // minimum. Faces t < nF/3 carry a g-length and a g-orthogonal direction (size and angle), faces
  // nF/3 ≤ t < 2nF/3 only a g-length (size only), the rest nothing.
  const Mesh mesh = test::makeGrid(8, 8);
  const Geometry geo = geometryOf(mesh);
  const int nF = static_cast<int>(mesh.n_faces());
  Mat2 gw;
  gw << 2.0, 0.6, 0.6, 1.2;
  Design design;
  for (int t = 0; t < 2 * nF / 3; ++t) {
    const double phi = 0.7 * t;
    const Vec2 u(std::cos(phi), std::sin(phi));
    const Vec2 gu = gw * u;
    design.directions.push_back({t, Vec3(u.x(), u.y(), 0), 1 / std::sqrt(u.dot(gw * u))});
    if (t < nF / 3) design.directions.push_back({t, Vec3(-gu.y(), gu.x(), 0), std::nullopt});
  }
  const MetricConstraintsResult c = buildMetricConstraints(mesh, geo, design);
  ASSERT_TRUE(c.status.ok()) << c.status.message;
  const MetricResult r = optimizeMetric(mesh, geo, c.constraints);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_EQ(static_cast<int>(r.face_size_deviation_pct.size()), nF);
  ASSERT_EQ(static_cast<int>(r.face_angle_deviation_deg.size()), nF);
  // Bound: the solve recovers 𝔤 to ‖δ𝔤‖ ≤ 1e-8 (zero-residual problem, gauge bias τ/w_d·|𝔤| ≈ 1e-10;
  // DenseNonlinearConstraintsRecovered). A length l_g = (dᵀe^𝔤d)^(−1/2) then moves by a relative
  // ≤ ½‖δ𝔤‖ = 5e-9 (5e-7 %), a g-angle by ≤ ‖δ𝔤‖·e^{ρ_max} ≲ 3e-8 rad (2e-6°) for this g_w's anisotropy
  // (eigenvalue ratio < 3). Both bounds with a 10× margin.
  for (int t = 0; t < nF; ++t) {
    const double s = r.face_size_deviation_pct[t], a = r.face_angle_deviation_deg[t];
    if (t < 2 * nF / 3) {
      ASSERT_TRUE(std::isfinite(s)) << "face " << t;
      EXPECT_LT(s, 5e-6) << "face " << t;
    } else {
      EXPECT_TRUE(std::isnan(s)) << "face " << t << " has no sizing constraint but deviation " << s;
    }
    if (t < nF / 3) {
      ASSERT_TRUE(std::isfinite(a)) << "face " << t;
      EXPECT_LT(a, 2e-5) << "face " << t;
    } else {
      EXPECT_TRUE(std::isnan(a)) << "face " << t << " has no angle constraint but deviation " << a;
    }
  }
}

TEST(FaceDeviation, UnattainableLengthShowsOnItsFaceAndInTheMean) {
  // Every face carries a g-length l = 1 along the world x axis except face f0, which asks for
  // l = 0.2: the smoothness keeps f0's metric near its neighbours', so its constraint cannot be met.
  // Each face has exactly one sizing constraint, so S_δ (the mean over constraints) must equal the
  // mean of the per-face values, and f0's value must be the largest one and equal |l_g − l|/l·100
  // recomputed here from the returned metric.
  const Mesh mesh = test::makeGrid(8, 8);
  const Geometry geo = geometryOf(mesh);
  const int nF = static_cast<int>(mesh.n_faces());
  const int f0 = nF / 2 + 5;
  Design design;
  for (int t = 0; t < nF; ++t) design.directions.push_back({t, Vec3(1, 0, 0), t == f0 ? 0.2 : 1.0});
  const MetricConstraintsResult c = buildMetricConstraints(mesh, geo, design);
  ASSERT_TRUE(c.status.ok()) << c.status.message;
  const MetricResult r = optimizeMetric(mesh, geo, c.constraints);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_EQ(c.constraints.lengths.size(), static_cast<size_t>(nF));

  const LengthConstraint* L0 = nullptr;
  for (const auto& l : c.constraints.lengths)
    if (l.face == f0) L0 = &l;
  ASSERT_NE(L0, nullptr);
  const Mat2 g0 = expSym(r.metric.logG[f0]);
  const double lg = 1 / std::sqrt(L0->d.dot(g0 * L0->d));
  const double expected = std::abs(lg - L0->l) / L0->l * 100;
  // Same formula on the same doubles: agreement to rounding (1e-12 relative).
  EXPECT_NEAR(r.face_size_deviation_pct[f0], expected, 1e-12 * std::max(1.0, expected));
  EXPECT_GT(expected, 10.0) << "the constraint on f0 was expected to be unattainable";

  double sum = 0, largest = 0;
  int largestFace = -1;
  for (int t = 0; t < nF; ++t) {
    const double v = r.face_size_deviation_pct[t];
    ASSERT_TRUE(std::isfinite(v)) << "face " << t;
    sum += v;
    if (v > largest) {
      largest = v;
      largestFace = t;
    }
    EXPECT_TRUE(std::isnan(r.face_angle_deviation_deg[t]));  // no angle constraints at all
  }
  EXPECT_EQ(largestFace, f0);
  EXPECT_NEAR(r.size_deviation_pct, sum / nF, 1e-12 * r.size_deviation_pct);
  EXPECT_TRUE(std::isnan(r.angle_deviation_deg));
}

}  // namespace
}  // namespace mf
