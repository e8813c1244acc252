// Automatic principal-curvature constraints on noisy input (autos.curvature, Sec. 3.1's double
// constraints from the curvature tensor): on a sphere every direction is principal and the two
// curvatures are equal, so the true constraint is isotropic; a scan's noise must not make it
// anisotropic. GeometryOptions::curvature_radius_rel sets the estimator's neighbourhood
// (curvature_tensor.h); 0 is the one-ring estimate the project used before.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/design/design.h"
#include "core/geometry/geometry.h"
#include "core/metric/metric_constraints.h"
#include "metric/noisy_sphere.h"

namespace mf {
namespace {

// ρ = ln(l_big / l_small) of a log-space double constraint: the norm of its trace-free part
// (𝔤 = m I + [[p, q], [q, −p]] has eigenvalues m ± ρ, ρ = √(p² + q²), and l = e^{−λ/2}).
double anisotropy(const Mat2& logG) {
  const double p = 0.5 * (logG(0, 0) - logG(1, 1)), q = 0.5 * (logG(0, 1) + logG(1, 0));
  return std::hypot(p, q);
}

struct AutoStats {
  double meanRho = 0;      // mean anisotropy of the automatic double constraints
  double meanLogSize = 0;  // mean |ln(l_geometric / R)|: the size error against the true 1/k = R
  std::size_t count = 0;
};

// The automatic constraints' statistics with the tensor over a ball of radiusRel · diagonal and
// the soft threshold curvature_ratio_min = ratioMin (1: off, the raw estimate).
AutoStats curvatureConstraintStats(const Mesh& mesh, double radiusRel, double R, double ratioMin = 1) {
  GeometryOptions go;
  go.curvature_radius_rel = radiusRel;
  GeometryResult g = computeGeometry(mesh, go);
  EXPECT_TRUE(g.status.ok()) << g.status.message;
  Design d;
  d.autos.curvature = true;
  d.autos.s_min = 1e-3 * R;  // clamps far from the true size R, so they do not hide the estimate
  d.autos.s_max = 1e3 * R;
  d.autos.curvature_ratio_max = 1e3;
  d.autos.curvature_ratio_min = ratioMin;
  MetricConstraintsResult mc = buildMetricConstraints(mesh, g.geometry, d);
  EXPECT_TRUE(mc.status.ok()) << mc.status.message;
  AutoStats s;
  for (const LogTarget& lt : mc.constraints.doubles) {
    if (lt.source != "autos.curvature") continue;
    s.meanRho += anisotropy(lt.logG);
    // Trace part m = (a + c)/2 = −ln(l_min l_max) = −2 ln l_geometric.
    s.meanLogSize += std::abs(-0.5 * 0.5 * (lt.logG(0, 0) + lt.logG(1, 1)) - std::log(R));
    ++s.count;
  }
  if (s.count) {
    s.meanRho /= s.count;
    s.meanLogSize /= s.count;
  }
  return s;
}

TEST(AutoCurvature, NoisySphereGivesNearIsotropicConstraintsWithABallEstimate) {
  // Unit sphere, 20480 faces (h ≈ 0.033), every vertex moved radially by up to ±0.15 h. The true
  // constraint is isotropic with size R = 1. Noise model: a vertex moved by δ tilts its faces by
  // ~δ/(0.87 h), so the dihedral angles carry an error σ_β ≈ 1.33·(δ_rms/h) = 1.33·0.15/√3 = 0.115
  // rad against the true β = h/R ≈ 0.033: the one-ring tensor (13 faces, ~20 edges) has a relative
  // error ≈ σ_β √20 / (13·0.43 h² · 1/R) / h ≈ 1.7 — its eigen-directions are noise and its
  // anisotropy ρ is O(1). A ball of radius r holds n ≈ π r² / (0.43 h²) faces and the error falls
  // as 1/√n: at the default r = 1 % of the diagonal (3.46) = 0.035 ≈ 1 h it barely helps on this
  // coarse sphere, so the test sets r = 5 h (n ≈ 180, error ≈ 1.7·√(13/180) ≈ 0.45): the mean
  // anisotropy must fall at least 2× (√(180/13)/2 ≈ 1.9 would be the pure 1/√n law at equal
  // clipping; we ask for less than half of the one-ring value) and the mean size error too.
  const double R = 1;
  Mesh mesh = test::noisySphere(R, 5, 0.15);
  const double diag = 2 * std::sqrt(3.0) * R;
  const double h = 0.033;
  const AutoStats oneRing = curvatureConstraintStats(mesh, 0, R);
  const AutoStats ball = curvatureConstraintStats(mesh, 5 * h / diag, R);
  std::printf("[noisy sphere] one ring: mean rho %.3f, mean |ln size| %.3f; ball r = 5h: %.3f, %.3f (%zu faces)\n",
              oneRing.meanRho, oneRing.meanLogSize, ball.meanRho, ball.meanLogSize, ball.count);
  ASSERT_EQ(oneRing.count, mesh.n_faces());
  ASSERT_EQ(ball.count, mesh.n_faces());
  ASSERT_GT(oneRing.meanRho, 0.3) << "the noise no longer spoils the one-ring estimate; the test checks nothing";
  EXPECT_LT(ball.meanRho, 0.5 * oneRing.meanRho);
  EXPECT_LT(ball.meanLogSize, 0.5 * oneRing.meanLogSize);
}

TEST(AutoCurvature, ExactSphereStaysIsotropicAtEveryRadius) {
  // Without noise the ball estimate on a sphere stays 1/R up to O(h/R) for every radius (the bias
  // of a ball of radius r on a sphere is O(r²/R²) in the trace-free part: the normals inside the
  // ball turn by at most r/R and the projection onto the face plane loses cos(r/R)); with r up to
  // 0.1 R the anisotropy stays below the one-ring discretization level plus (r/R)² = 0.01.
  const double R = 1;
  Mesh mesh = test::noisySphere(R, 4, 0);
  const double diag = 2 * std::sqrt(3.0) * R;
  const AutoStats oneRing = curvatureConstraintStats(mesh, 0, R);
  for (double r : {0.02, 0.05, 0.1}) {
    const AutoStats ball = curvatureConstraintStats(mesh, r / diag, R);
    EXPECT_LT(ball.meanRho, oneRing.meanRho + r * r) << "radius " << r;
    EXPECT_LT(ball.meanLogSize, oneRing.meanLogSize + r * r) << "radius " << r;
  }
}

TEST(AutoCurvature, SoftThresholdShrinksTheAnisotropyAtTheSameArea) {
  // Per face, against the raw constraint (ratio_min = 1) of the same tensor: the trace part
  // m = −ln(l_min l_max) is unchanged (the area of the unit circle is kept), the directions are
  // unchanged, and ρ becomes ρ_max·max(0, ρ − ρ₀)/(ρ_max − ρ₀), ρ₀ = ln 1.5, ρ_max = ln 5
  // (metric_constraints.h); both to rounding of log/exp of numbers of order 1 (1e-12).
  Mesh mesh = test::noisySphere(1, 3, 0.3);
  GeometryResult g = computeGeometry(mesh);
  ASSERT_TRUE(g.status.ok());
  auto build = [&](double ratioMin) {
    Design d;
    d.autos.curvature = true;
    d.autos.s_min = 1e-3;
    d.autos.s_max = 1e3;
    d.autos.curvature_ratio_min = ratioMin;
    MetricConstraintsResult mc = buildMetricConstraints(mesh, g.geometry, d);
    EXPECT_TRUE(mc.status.ok()) << mc.status.message;
    return mc.constraints.doubles;
  };
  const auto raw = build(1), soft = build(1.5);
  ASSERT_EQ(raw.size(), soft.size());
  const double rho0 = std::log(1.5), rhoMax = std::log(5.0);
  int isotropic = 0, capped = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    ASSERT_EQ(raw[i].face, soft[i].face);
    const double rho = anisotropy(raw[i].logG), expected = rhoMax * std::max(0.0, rho - rho0) / (rhoMax - rho0);
    EXPECT_NEAR(anisotropy(soft[i].logG), expected, 1e-12);
    EXPECT_NEAR(raw[i].logG.trace(), soft[i].logG.trace(), 1e-12);
    if (expected > 1e-6) {  // the same eigenvectors: the frames' first columns are parallel
      const Vec2 a = raw[i].F.col(0).normalized(), b = soft[i].F.col(0).normalized();
      EXPECT_NEAR(std::abs(a.x() * b.y() - a.y() * b.x()), 0, 1e-9);
    }
    isotropic += expected == 0;
    capped += std::abs(rho - rhoMax) < 1e-12;
  }
  std::printf("[soft threshold] %zu faces: %d made isotropic, %d at the cap\n", raw.size(), isotropic, capped);
  EXPECT_GT(isotropic, 0);  // the property is exercised on both sides of the threshold
  EXPECT_LT(isotropic, static_cast<int>(raw.size()));
}

}  // namespace
}  // namespace mf
