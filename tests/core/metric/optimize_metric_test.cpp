// optimizeMetric + buildMetricConstraints (paper Sec. 3): recovery of consistent dense constraints,
// interpolation of sparse ones, curve constraints (App. B), features, conflicts, solver behaviour.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "core/metric/sym2.h"
#include "metric_test_checks.h"
#include "metric_test_meshes.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::geometryOf;
using test::expectNonIncreasing;

struct Solved {
  MetricConstraintsResult constraints;
  MetricResult metric;
};

Solved solve(const Mesh& mesh, const Geometry& geo, const Design& design, const MetricOptions& opt = {}) {
  Solved s;
  s.constraints = buildMetricConstraints(mesh, geo, design);
  EXPECT_TRUE(s.constraints.status.ok()) << s.constraints.status.message;
  if (s.constraints.status.ok()) s.metric = optimizeMetric(mesh, geo, s.constraints.constraints, opt);
  return s;
}

// World tensor (in the z = 0 plane) → B̄_t coordinates of face t.
Mat2 toFaceTensor(const Geometry& geo, int t, const Mat2& world) {
  Mat2 E;
  E << geo.e1[t].x(), geo.e2[t].x(), geo.e1[t].y(), geo.e2[t].y();
  return E.transpose() * world * E;
}

TEST(OptimizeMetric, DenseDoubleConstraintsRecoveredInOneFactorization) {
  const Mesh mesh = test::makeGrid(12, 12);
  const Geometry geo = geometryOf(mesh);
  const double a = 0.5, l1 = 0.1, l2 = 0.3;
  const Vec3 d1(std::cos(a), std::sin(a), 0), d2(-std::sin(a), std::cos(a), 0);
  Design design;
  for (int t = 0; t < static_cast<int>(mesh.n_faces()); ++t) design.frames.push_back({t, d1, d2, l1, l2, 1});
  const Solved s = solve(mesh, geo, design);
  ASSERT_TRUE(s.metric.status.ok()) << s.metric.status.message;
  EXPECT_TRUE(s.metric.linear);
  EXPECT_EQ(s.metric.iterations, 1);
  // ln g_world = D diag(−2 ln l1, −2 ln l2) Dᵀ.
  Mat2 D;
  D << d1.x(), d2.x(), d1.y(), d2.y();
  const Mat2 logWorld = D * Eigen::Vector2d(-2 * std::log(l1), -2 * std::log(l2)).asDiagonal() * D.transpose();
  double err = 0;
  for (int t = 0; t < static_cast<int>(mesh.n_faces()); ++t)
    err = std::max(err, (s.metric.metric.logG[t] - toFaceTensor(geo, t, logWorld)).norm());
  // The constant world tensor has zero smoothness energy and meets every constraint; the only
  // deviation is the gauge term's bias τ/w_d·|𝔤| ≈ 1e-10 · 5 and solver rounding.
  EXPECT_LT(err, 1e-8);
  EXPECT_LT(s.metric.size_deviation_pct, 1e-6);
  EXPECT_LT(s.metric.angle_deviation_deg, 1e-6);
  EXPECT_LT(s.metric.alignment_error_p90, 1e-12);
  EXPECT_GT(s.metric.alignment_error_initial_p50, 0.5);  // ḡ = I is far from the target
}

TEST(OptimizeMetric, DenseNonlinearConstraintsRecovered) {
  // Every face: one direction with its g-length (Eq. 3) and a second direction g-orthogonal to it
  // (Eq. 1), both through the cosine-law penalty P. A constant world metric satisfies all of them and
  // has zero smoothness energy, so it is the global minimum with E = gauge only.
  const Mesh mesh = test::makeGrid(8, 8);
  const Geometry geo = geometryOf(mesh);
  Mat2 gw;
  gw << 2.0, 0.6, 0.6, 1.2;  // SPD world metric
  Design design;
  const int nF = static_cast<int>(mesh.n_faces());
  for (int t = 0; t < nF; ++t) {
    const double phi = 0.7 * t;
    const Vec2 u(std::cos(phi), std::sin(phi));
    const Vec2 gu = gw * u;
    const Vec2 w(-gu.y(), gu.x());  // uᵀ g w = 0
    design.directions.push_back({t, Vec3(u.x(), u.y(), 0), 1 / std::sqrt(u.dot(gw * u))});
    design.directions.push_back({t, Vec3(w.x(), w.y(), 0), std::nullopt});
  }
  const Solved s = solve(mesh, geo, design);
  ASSERT_TRUE(s.metric.status.ok()) << s.metric.status.message;
  EXPECT_FALSE(s.metric.linear);
  EXPECT_TRUE(s.metric.converged);
  expectNonIncreasing(s.metric.energy_history);
  const Mat2 logWorld = logSym(gw);
  double err = 0;
  for (int t = 0; t < nF; ++t) err = std::max(err, (s.metric.metric.logG[t] - toFaceTensor(geo, t, logWorld)).norm());
  // Gauss–Newton on a zero-residual problem converges quadratically; the bias of the gauge term is
  // ≤ τ/w_d·|𝔤| ≈ 1e-10.
  EXPECT_LT(err, 1e-8);
  EXPECT_LT(s.metric.angle_deviation_deg, 1e-6);
  EXPECT_LT(s.metric.size_deviation_pct, 1e-6);
}

TEST(OptimizeMetric, SparseScalesInterpolateWithoutOvershoot) {
  std::vector<std::pair<std::string, Mesh>> meshes;
  meshes.emplace_back("grid", test::makeGrid(20, 20));
  LoadMeshResult spot = loadMeshFromFile(test::examplesDir() + "/spot.obj");
  ASSERT_TRUE(spot.status.ok()) << spot.status.message;
  meshes.emplace_back("spot", std::move(spot.mesh));
  for (auto& [name, mesh] : meshes) {
    const Geometry geo = geometryOf(mesh);
    const int nF = static_cast<int>(mesh.n_faces());
    const std::vector<double> s = {0.5, 2.0, 1.0, 1.5, 0.8};
    Design design;
    for (size_t i = 0; i < s.size(); ++i) design.scales.push_back({{static_cast<int>((i * 7919 + 13) % nF)}, s[i]});
    design.params.lambda_star = 1;  // pure covariant part: a positive-weight graph Laplacian
    const Solved r = solve(mesh, geo, design);
    ASSERT_TRUE(r.metric.status.ok()) << name << ": " << r.metric.status.message;
    EXPECT_TRUE(r.metric.linear);
    // m = (a + c)/2 = −2 ln s must stay within the constrained range (discrete maximum principle of
    // a Laplacian with positive weights); tolerance: solver rounding relative to the range.
    const double lo = -2 * std::log(2.0), hi = -2 * std::log(0.5), tol = 1e-9 * (hi - lo);
    double pq = 0;
    for (int t = 0; t < nF; ++t) {
      const Mat2& L = r.metric.metric.logG[t];
      const double m = 0.5 * (L(0, 0) + L(1, 1));
      EXPECT_GE(m, lo - tol) << name << " face " << t;
      EXPECT_LE(m, hi + tol) << name << " face " << t;
      pq = std::max(pq, std::hypot(0.5 * (L(0, 0) - L(1, 1)), L(0, 1)));
    }
    // Scales and smoothness never create anisotropy: transport maps isotropic tensors to themselves.
    EXPECT_LT(pq, 1e-10) << name;
  }
}

TEST(OptimizeMetric, DefaultSmoothnessOvershootIsSmall) {
  // With the paper's λ* = 0.95 the Laplacian (biharmonic) part may overshoot a little; it stays
  // within 5 % of the range (a property of the mix, measured against the pure covariant case).
  const Mesh mesh = test::makeGrid(20, 20);
  const Geometry geo = geometryOf(mesh);
  Design design;
  design.scales.push_back({{10, 11}, 0.5});
  design.scales.push_back({{700, 701}, 2.0});
  const Solved r = solve(mesh, geo, design);
  ASSERT_TRUE(r.metric.status.ok());
  const double lo = -2 * std::log(2.0), hi = -2 * std::log(0.5);
  for (const Mat2& L : r.metric.metric.logG) {
    const double m = 0.5 * (L(0, 0) + L(1, 1));
    EXPECT_GE(m, lo - 0.05 * (hi - lo));
    EXPECT_LE(m, hi + 0.05 * (hi - lo));
  }
}

// Mean |½ ∇̄_n ln(dᵀ g d) − κ| over the curve constraints (finite difference to t_n): the
// geodesic curvature of the curve in g by App. B (zero when the curve is a g-geodesic).
double meanGeodesicCurvatureDefect(const Mesh& mesh, const Geometry& geo, const MetricConstraints& mc,
                                   const Metric* metric) {
  double sum = 0;
  int n = 0;
  for (const CurveConstraint& c : mc.curves) {
    if (c.faceN < 0) continue;
    auto lnQ = [&](int t, const Vec2& d) {
      const Mat2 g = metric ? expSym(metric->logG[t]) : Mat2::Identity();
      return std::log(d.dot(g * d));
    };
    const Vec2 dn = rotation(transportAngle(mesh, geo.thetaBar, c.edgeN, c.face)) * c.d;
    sum += std::abs(0.5 * (lnQ(c.faceN, dn) - lnQ(c.face, c.d)) / c.hN - c.r);
    ++n;
  }
  return n ? sum / n : 0;
}

TEST(OptimizeMetric, BoundaryCurveBecomesGeodesic) {
  const Mesh mesh = test::makeDisk(12);
  const Geometry geo = geometryOf(mesh);
  Design design;
  design.autos.boundary = true;
  const Solved s = solve(mesh, geo, design);
  ASSERT_TRUE(s.metric.status.ok()) << s.metric.status.message;
  expectNonIncreasing(s.metric.energy_history);
  const MetricConstraints& mc = s.constraints.constraints;
  ASSERT_GT(mc.curves.size(), 60u);  // 72 boundary edges
  const double before = meanGeodesicCurvatureDefect(mesh, geo, mc, nullptr);
  const double after = meanGeodesicCurvatureDefect(mesh, geo, mc, &s.metric.metric);
  EXPECT_GT(before, 0.5);  // κ ≈ 1 on the unit circle
  EXPECT_LT(after, before / 10) << "before " << before << " after " << after;
  // The metric grows inward (cylinder-like: circles are g-geodesics when |d|_g ∝ 1/r near the rim).
  const double mRim = 0.5 * s.metric.metric.logG[mc.curves[0].face].trace();
  const double mN = 0.5 * s.metric.metric.logG[mc.curves[0].faceN].trace();
  EXPECT_GT(mN, mRim);
}

// The largest anisotropy |z| = ½ |λ₁ − λ₂| of ln g over the faces (0 for a conformal metric).
double maxAnisotropy(const Metric& metric) {
  double a = 0;
  for (const Mat2& L : metric.logG) a = std::max(a, std::hypot(0.5 * (L(0, 0) - L(1, 1)), 0.5 * (L(0, 1) + L(1, 0))));
  return a;
}

// A flat domain whose only constraints are its boundary curves: a parallel anisotropy costs no
// smoothness there, and the rate terms of E_Ac can be met by turning the metric's anisotropy against
// the tangent instead of by sizing, so without the orthogonality term the long-run optimum drifts
// into a global anisotropy (optimize_metric.h). With w_perp = w_c the metric stays near-conformal,
// converges, and the boundary is still a g-geodesic (App. B, whose frame has dᵀgn = 0).
TEST(OptimizeMetric, CurveOrthogonalityKeepsAFlatBoundaryDesignFromDriftingIntoAnisotropy) {
  Mesh mesh = test::makeDisk(12);
  for (auto v : mesh.vertices()) {  // an ellipse of axes 2 and 1: the boundary's κ varies 0.25..4
    Mesh::Point p = mesh.point(v);
    mesh.set_point(v, Mesh::Point(2 * p[0], p[1], 0));
  }
  const Geometry geo = geometryOf(mesh);
  MetricOptions opt;
  opt.max_iterations = 400;
  Design design;
  design.autos.boundary = true;
  const Solved free = solve(mesh, geo, design, opt);
  design.params.w_perp = design.params.w_c;
  const Solved kept = solve(mesh, geo, design, opt);
  ASSERT_TRUE(kept.metric.status.ok()) << kept.metric.status.message;
  expectNonIncreasing(kept.metric.energy_history);
  // Without the term: converges (given the iterations) only after the drift, to an anisotropy whose
  // principal lengths differ by more than e¹ on some face.
  EXPECT_GT(maxAnisotropy(free.metric.metric), 1.0);
  EXPECT_GT(free.metric.iterations, 50);  // beyond the default cap: the result there is mid-drift
  // With it: a Newton-like few iterations, and an anisotropy at least 10× smaller than the drift's.
  EXPECT_TRUE(kept.metric.converged);
  EXPECT_LE(kept.metric.iterations, 20);
  EXPECT_LT(maxAnisotropy(kept.metric.metric), 0.1 * maxAnisotropy(free.metric.metric));
  const MetricConstraints& mc = kept.constraints.constraints;
  const double before = meanGeodesicCurvatureDefect(mesh, geo, mc, nullptr);
  const double after = meanGeodesicCurvatureDefect(mesh, geo, mc, &kept.metric.metric);
  EXPECT_GT(before, 0.5);
  EXPECT_LT(after, before / 10) << "before " << before << " after " << after;
}

TEST(OptimizeMetric, MetricMayJumpAcrossFeatureWhileTangentialLengthIsContinuous) {
  const int n = 8;
  const Mesh mesh = test::makeFold(n);
  const Geometry geo = geometryOf(mesh);
  int nFeat = 0;
  for (bool f : geo.feature) nFeat += f;
  ASSERT_EQ(nFeat, n);  // the fold line
  // Side A (z = 0, x < −0.5): g = diag(4, 1) in (x, y): short across the fold, unit along it.
  // Side B (x = 0, z > 0.5): g = I. The tangential (y) length is 1 on both sides.
  auto build = [&](bool cut) {
    Design design;
    design.autos.features = true;
    for (int t = 0; t < static_cast<int>(mesh.n_faces()); ++t) {
      const Vec3 c = geo.centroid[t];
      if (c.z() < 1e-12 && c.x() < -0.5) design.frames.push_back({t, Vec3(1, 0, 0), Vec3(0, 1, 0), 0.5, 1.0, 1});
      if (c.x() > -1e-12 && c.z() > 0.5) design.scales.push_back({{t}, 1.0});
    }
    MetricConstraintOptions o;
    o.cut_features = cut;
    MetricConstraintsResult cr = buildMetricConstraints(mesh, geo, design, o);
    EXPECT_TRUE(cr.status.ok()) << cr.status.message;
    return cr;
  };
  auto jumps = [&](const MetricConstraintsResult& cr, const MetricResult& mr, double& normalJump, double& tanJump) {
    normalJump = tanJump = 0;
    int k = 0;
    for (const CurveConstraint& c : cr.constraints.curves) {
      if (c.faceAcross < 0) continue;
      const Mat2 gt = expSym(mr.metric.logG[c.face]), gx = expSym(mr.metric.logG[c.faceAcross]);
      const double phi = transportAngle(mesh, geo.thetaBar, c.edgeAcross, c.face);
      const Vec2 dx = rotation(phi) * c.d, nx = rotation(phi) * c.n;
      tanJump += std::abs(std::log(c.d.dot(gt * c.d)) - std::log(dx.dot(gx * dx)));
      normalJump += std::abs(std::log(c.n.dot(gt * c.n)) - std::log(nx.dot(gx * nx)));
      ++k;
    }
    normalJump /= k;
    tanJump /= k;
  };
  const MetricConstraintsResult cut = build(true), uncut = build(false);
  const MetricResult mCut = optimizeMetric(mesh, geo, cut.constraints), mUncut = optimizeMetric(mesh, geo, uncut.constraints);
  ASSERT_TRUE(mCut.status.ok()) << mCut.status.message;
  ASSERT_TRUE(mUncut.status.ok()) << mUncut.status.message;
  expectNonIncreasing(mCut.energy_history);
  double nCut, tCut, nUncut, tUncut;
  jumps(cut, mCut, nCut, tCut);
  jumps(uncut, mUncut, nUncut, tUncut);
  // Targets differ by ln 4 ≈ 1.39 in the normal direction and not at all tangentially.
  EXPECT_GT(nCut, 0.5 * std::log(4.0)) << "the cut lets the metric jump";
  EXPECT_LT(tCut, 0.05 * std::log(4.0)) << "tangential length stays continuous";
  EXPECT_GT(nCut, 2 * nUncut) << "without the cut the smoothness energy blurs the jump";
}

TEST(MetricConstraints, ConflictsAreErrorsNamingFaceAndPrimitives) {
  const Mesh mesh = test::makeGrid(3, 3);
  const Geometry geo = geometryOf(mesh);
  {
    Design d;
    d.scales.push_back({{2, 3}, 1.0});
    d.scales.push_back({{3}, 2.0});
    const auto r = buildMetricConstraints(mesh, geo, d);
    EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
    EXPECT_NE(r.status.message.find("face 3"), std::string::npos) << r.status.message;
    EXPECT_NE(r.status.message.find("scales[0]"), std::string::npos) << r.status.message;
    EXPECT_NE(r.status.message.find("scales[1]"), std::string::npos) << r.status.message;
  }
  {
    Design d;  // the same scale twice is no conflict
    d.scales.push_back({{3}, 2.0});
    d.scales.push_back({{3}, 2.0});
    EXPECT_TRUE(buildMetricConstraints(mesh, geo, d).status.ok());
  }
  {
    Design d;
    d.scales.push_back({{5}, 1.0});
    d.frames.push_back({5, Vec3(1, 0, 0), Vec3(0, 1, 0), 1.0, 2.0, 1});
    const auto r = buildMetricConstraints(mesh, geo, d);
    EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
    EXPECT_NE(r.status.message.find("frames[0]"), std::string::npos) << r.status.message;
  }
  {
    Design d;
    for (int i = 0; i < 3; ++i) d.directions.push_back({4, Vec3(1, i, 0), std::nullopt});
    const auto r = buildMetricConstraints(mesh, geo, d);
    EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
    EXPECT_NE(r.status.message.find("face 4"), std::string::npos) << r.status.message;
  }
  {
    Design d;
    d.angles.push_back({1, Vec3(1, 0, 0), Vec3(-2, 0, 0)});
    EXPECT_EQ(buildMetricConstraints(mesh, geo, d).status.code, StatusCode::InvalidInput);
    d.angles[0] = {1, Vec3(0, 0, 1), Vec3(1, 0, 0)};  // normal to the face
    EXPECT_EQ(buildMetricConstraints(mesh, geo, d).status.code, StatusCode::InvalidInput);
    d.angles[0] = {99, Vec3(0, 1, 0), Vec3(1, 0, 0)};
    const auto r = buildMetricConstraints(mesh, geo, d);
    EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
    EXPECT_NE(r.status.message.find("angles[0].face"), std::string::npos) << r.status.message;
  }
  {
    Design d;
    d.scales.push_back({{0}, -1.0});
    EXPECT_EQ(buildMetricConstraints(mesh, geo, d).status.code, StatusCode::InvalidInput);
  }
}

TEST(MetricConstraints, CurvatureAndFeatureSizingFollowTheirFormulas) {
  const Mesh mesh = test::makeDisk(6);
  const Geometry geo = geometryOf(mesh);
  Design d;
  d.autos.boundary = true;
  d.autos.feature_sizing = true;
  const auto r = buildMetricConstraints(mesh, geo, d);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const double eps = 1e-4 * geo.bboxDiagonal, sMin = kDefaultSMinRel * geo.bboxDiagonal,
               sMax = kDefaultSMaxRel * geo.bboxDiagonal;
  ASSERT_FALSE(r.constraints.lengths.empty());
  for (const auto& l : r.constraints.lengths) {
    EXPECT_GE(l.l, sMin);
    EXPECT_LE(l.l, sMax);
  }
  // κ ≈ 1 on the unit circle: Eq. 4 gives 2√(ε(2 − ε)) ≈ 0.0057 with ε = 2.83e-4, inside the clamps.
  const double expected = std::clamp(2 * std::sqrt(eps * (2 - eps)), sMin, sMax);
  EXPECT_NEAR(r.constraints.lengths[0].l, expected, 0.2 * expected);
  EXPECT_EQ(r.constraints.curves.size(), r.constraints.lengths.size());
}

TEST(OptimizeMetric, WarmStartCancelAndReport) {
  const Mesh mesh = test::makeDisk(8);
  const Geometry geo = geometryOf(mesh);
  Design design;
  design.autos.boundary = true;
  design.scales.push_back({{0}, 1.0});
  const auto cr = buildMetricConstraints(mesh, geo, design);
  ASSERT_TRUE(cr.status.ok());
  const MetricResult first = optimizeMetric(mesh, geo, cr.constraints);
  ASSERT_TRUE(first.status.ok()) << first.status.message;
  EXPECT_GT(first.iterations, 1);
  const MetricResult again = optimizeMetric(mesh, geo, cr.constraints, {}, {}, &first.metric);
  ASSERT_TRUE(again.status.ok()) << again.status.message;
  EXPECT_LE(again.iterations, 2);
  EXPECT_LE(again.energy_final, first.energy_final * (1 + 1e-9));
  // Cancel at the first report.
  int calls = 0;
  const MetricResult cancelled = optimizeMetric(mesh, geo, cr.constraints, {}, [&](const Progress& p) {
    ++calls;
    EXPECT_EQ(p.stage, "metric");
    return ProgressAction::Cancel;
  });
  EXPECT_EQ(cancelled.status.code, StatusCode::Cancelled);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(cancelled.metric.logG.size(), mesh.n_faces());
  // An iteration cap below what is needed gives NotConverged with the best metric so far.
  MetricOptions one;
  one.max_iterations = 1;
  const MetricResult capped = optimizeMetric(mesh, geo, cr.constraints, one);
  EXPECT_EQ(capped.status.code, StatusCode::NotConverged);
  EXPECT_LT(capped.energy_final, capped.energy_initial);
  EXPECT_EQ(capped.metric.logG.size(), mesh.n_faces());
  // Bad warm start.
  Metric bad;
  bad.logG.assign(mesh.n_faces(), Mat2::Zero());
  bad.logG[3](0, 0) = std::nan("");
  EXPECT_EQ(optimizeMetric(mesh, geo, cr.constraints, {}, {}, &bad).status.code, StatusCode::InvalidInput);
  // Report keys.
  const nlohmann::json j = metricReportToJson(first);
  for (const char* k : {"iterations", "converged", "energy_initial", "energy_final", "size_deviation_pct",
                        "angle_deviation_deg", "alignment_error_p50", "alignment_error_p90"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["iterations"].get<int>(), first.iterations);
  EXPECT_EQ(j["factorizations"].get<int>(), first.factorizations);
  EXPECT_GE(first.factorizations, 1);  // a nonlinear design factorizes at least once (start or Newton)
  EXPECT_EQ(j["cg_iterations"].get<int>(), first.cg_iterations);
  EXPECT_TRUE(j["alignment_error_p50"].is_null());  // no double constraints in this design
  EXPECT_EQ(j["energy_history"].size(), first.energy_history.size());
}

// The energy optimizeMetric evaluates is the header's formula, term by term, evaluated here
// independently (plain 2x2 matrices, no (m, p, q) split) at a random metric: agreement to rounding.
TEST(OptimizeMetric, EnergyIsTheDocumentedFormula) {
  const Mesh mesh = test::makeGrid(6, 5);
  const Geometry geo = geometryOf(mesh);
  const int nF = static_cast<int>(mesh.n_faces());
  Design design;
  for (int t = 0; t < nF; t += 3) design.frames.push_back({t, Vec3(1, 0.2 * t, 0), Vec3(-0.1 * t, 1, 0), 0.1 + 0.01 * t, 0.2, 1});
  for (int t = 1; t < nF; t += 6) design.scales.push_back({{t}, 0.05 + 0.01 * t});  // t ≡ 1 mod 3: no frame there
  const MetricConstraintsResult cr = buildMetricConstraints(mesh, geo, design);
  ASSERT_TRUE(cr.status.ok()) << cr.status.message;
  const MetricConstraints& mc = cr.constraints;
  Metric g;
  for (int t = 0; t < nF; ++t) {
    const double a = std::sin(1.3 * t), b = std::cos(0.7 * t), c = std::sin(0.4 * t + 1);
    g.logG.push_back((Mat2() << a, b, b, c).finished());
  }
  MetricOptions zero;
  zero.max_iterations = 0;
  const MetricResult r = optimizeMetric(mesh, geo, mc, zero, {}, &g);
  ASSERT_EQ(r.iterations, 0);
  const double M = geo.totalArea, lambda = (1 - mc.omega_c / 100) * mc.lambda_star;
  auto transported = [&](int e, int from, int to) {  // R̄ᵀ 𝔤_to R̄ in B̄_from coordinates
    const Mat2 R = rotation(transportAngle(mesh, geo.thetaBar, e, from));
    return Mat2(R.transpose() * g.logG[to] * R);
  };
  double Es = 0, Elap = 0;
  for (int e = 0; e < static_cast<int>(mesh.n_edges()); ++e) {
    const auto eh = mesh.edge_handle(e);
    if (mesh.is_boundary(eh) || mc.cut[e]) continue;
    const int i = mesh.face_handle(mesh.halfedge_handle(eh, 0)).idx(), j = mesh.face_handle(mesh.halfedge_handle(eh, 1)).idx();
    Es += 0.5 * (geo.area[i] + geo.area[j]) * (g.logG[i] - transported(e, i, j)).squaredNorm();
  }
  for (int t = 0; t < nF; ++t) {
    Mat2 sum = Mat2::Zero();
    for (auto h : mesh.fh_range(mesh.face_handle(t))) {
      const auto of = mesh.opposite_face_handle(h);
      const int e = mesh.edge_handle(h).idx();
      if (!of.is_valid() || mc.cut[e]) continue;
      sum += g.logG[t] - transported(e, t, of.idx());
    }
    Elap += geo.area[t] * sum.squaredNorm();
  }
  double Ss = 0, areaS = 0, Ed = 0, areaD = 0, gauge = 0;
  for (const ScaleTarget& s : mc.scales) {
    Ss += geo.area[s.face] * (g.logG[s.face] - Mat2::Identity() * std::log(1 / (s.s * s.s))).squaredNorm();
    areaS += geo.area[s.face];
  }
  for (const LogTarget& d : mc.doubles) {
    Ed += geo.area[d.face] * (g.logG[d.face] - d.logG).squaredNorm();
    areaD += geo.area[d.face];
  }
  for (int t = 0; t < nF; ++t) gauge += geo.area[t] * g.logG[t].squaredNorm();
  const double E = (lambda * Es + (1 - lambda) * Elap) / M + mc.w_s / areaS * Ss + mc.w_d / areaD * Ed + kGaugeWeight / M * gauge;
  // Sums of ~10² positive terms of size ~1: relative rounding ~1e-14.
  EXPECT_NEAR(r.energy_initial, E, 1e-12 * E);
  EXPECT_NEAR(r.energy_scale, mc.w_s / areaS * Ss, 1e-12 * E);
  EXPECT_NEAR(r.energy_direction, mc.w_d / areaD * Ed, 1e-12 * E);
}

// The linear-design solvers (split direct LDLᵀ and Jacobi-PCG) minimize the same energy. For the
// quadratic E = xᵀHx − 2bᵀx + c with H ⪰ λ_lo I: E(x) − E(x*) = rᵀH⁻¹r ≤ ‖r‖²/λ_lo and
// ‖x − x*‖ ≤ ‖r‖/λ_lo, r = Hx − b = ∇E/2. With a double constraint on every face (D = M) the data
// terms alone give H ⪰ min_t 2 w_d |t|/|M| · I (the smoothness part is PSD), which is λ_lo.
TEST(OptimizeMetric, LinearSolversAgreeWithinTheGradientBound) {
  LoadMeshResult lm = loadMeshFromFile(test::examplesDir() + "/spot.obj");
  ASSERT_TRUE(lm.status.ok()) << lm.status.message;
  const Geometry geo = geometryOf(lm.mesh);
  Design d;
  d.autos.curvature = true;
  const MetricConstraintsResult cr = buildMetricConstraints(lm.mesh, geo, d);
  ASSERT_TRUE(cr.status.ok()) << cr.status.message;
  const int nF = static_cast<int>(lm.mesh.n_faces());
  ASSERT_EQ(cr.constraints.doubles.size(), static_cast<size_t>(nF));
  MetricOptions direct, cg;
  direct.linear_solver = MetricLinearSolver::Direct;
  cg.linear_solver = MetricLinearSolver::ConjugateGradient;
  const MetricResult a = optimizeMetric(lm.mesh, geo, cr.constraints, direct);
  const MetricResult b = optimizeMetric(lm.mesh, geo, cr.constraints, cg);
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  EXPECT_TRUE(a.linear && b.linear);
  EXPECT_GT(b.cg_iterations, 0);
  EXPECT_FALSE(b.cg_fallback);
  EXPECT_EQ(a.energy_initial, b.energy_initial);
  EXPECT_NEAR(a.gradient_initial, b.gradient_initial, 1e-12 * a.gradient_initial);
  // Direct: exact to rounding (condition number × ε ≈ 1e3 · 1e-16, with margin).
  EXPECT_LE(a.gradient_final, 1e-10 * a.gradient_initial);
  // CG: its own stopping rule, plus rounding of the final residual evaluation.
  EXPECT_LE(b.gradient_final, cg.cg_tolerance * b.gradient_initial * (1 + 1e-6) + 1e-10 * a.gradient_initial);
  double lambdaLo = std::numeric_limits<double>::infinity();
  for (int t = 0; t < nF; ++t) lambdaLo = std::min(lambdaLo, 2 * cr.constraints.w_d * geo.area[t] / geo.totalArea);
  const double r = 0.5 * b.gradient_final, rDirect = 0.5 * a.gradient_final;
  EXPECT_LE(std::abs(b.energy_final - a.energy_final), (r * r + rDirect * rDirect) / lambdaLo + 1e-13 * a.energy_final);
  double dx = 0;
  for (int t = 0; t < nF; ++t) dx = std::max(dx, (a.metric.logG[t] - b.metric.logG[t]).norm());
  // ‖·‖_F of a face's 𝔤 is ≤ √2 ‖(m, p, q)‖ ≤ √2 ‖x − x*‖.
  EXPECT_LE(dx, std::sqrt(2.0) * (r + rDirect) / lambdaLo + 1e-12);
  EXPECT_FALSE(std::isnan(a.size_deviation_pct));
  EXPECT_NEAR(a.size_deviation_pct, b.size_deviation_pct, 1e-3 * a.size_deviation_pct);
}

// At a converged nonlinear result the gradient is small against the start's.
TEST(OptimizeMetric, GradientAtResultIsSmall) {
  const Mesh mesh = test::makeDisk(8);
  const Geometry geo = geometryOf(mesh);
  Design design;
  design.autos.boundary = true;
  design.scales.push_back({{0}, 1.0});
  const auto cr = buildMetricConstraints(mesh, geo, design);
  ASSERT_TRUE(cr.status.ok());
  const MetricResult r = optimizeMetric(mesh, geo, cr.constraints);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_FALSE(r.linear);
  // The convergence test accepts ‖∇E‖ ≤ gradient_tol ‖∇E(start)‖ or a step that cannot lower E by a
  // relative energy_tol; either way a Gauss–Newton minimum has a gradient far below the start's.
  EXPECT_LE(r.gradient_final, 1e-3 * r.gradient_initial) << r.gradient_final << " vs " << r.gradient_initial;
  // max_iterations = 0 only evaluates the start.
  MetricOptions zero;
  zero.max_iterations = 0;
  const MetricResult z = optimizeMetric(mesh, geo, cr.constraints, zero, {}, &r.metric);
  EXPECT_EQ(z.iterations, 0);
  EXPECT_NEAR(z.energy_initial, r.energy_final, 1e-12 * r.energy_final);
}

TEST(OptimizeMetric, TestMeshesAutoDesigns) {
  // Runtime: one sparse factorization of the 3#F normal equations costs ~#F^1.5 (2-ring stencil of
  // the Laplacian part), so this property test keeps to meshes up to kMaxFaces; the large ones run in
  // bench/bench_metric.cpp.
  constexpr size_t kMaxFaces = 6000, kMaxFacesNonlinear = 1500;
  int covered = 0;
  for (const std::string& path : test::testMeshes(test::MeshSet::Small)) {
    LoadMeshResult lm = loadMeshFromFile(path);
    ASSERT_TRUE(lm.status.ok()) << path << ": " << lm.status.message;
    if (lm.mesh.n_faces() > kMaxFaces) continue;
    ++covered;
    const Geometry geo = geometryOf(lm.mesh);
    {  // principal curvature double constraints everywhere: linear, one factorization
      Design d;
      d.autos.curvature = true;
      const Solved s = solve(lm.mesh, geo, d);
      ASSERT_TRUE(s.metric.status.ok()) << path << ": " << s.metric.status.message;
      EXPECT_TRUE(s.metric.linear);
      // Fig. 6: the optimized metric fits the curvature frames far better than ḡ.
      EXPECT_LT(s.metric.alignment_error_p50, s.metric.alignment_error_initial_p50) << path;
      EXPECT_LT(s.metric.alignment_error_p90, s.metric.alignment_error_initial_p90) << path;
    }
    if (lm.mesh.n_faces() <= kMaxFacesNonlinear) {  // features, boundaries and Eq. 4 sizing: nonlinear
      Design d;
      d.autos.features = d.autos.boundary = d.autos.feature_sizing = true;
      const Solved s = solve(lm.mesh, geo, d);
      // Converged: Newton with the second-order terms of the nonlinear residuals (and the 60° bound on
      // the curve terms' neighbours) reaches the tolerances; Gauss–Newton alone often stalled here.
      ASSERT_TRUE(s.metric.status.ok()) << path << ": " << s.metric.status.message;
      EXPECT_TRUE(s.metric.converged) << path;
      expectNonIncreasing(s.metric.energy_history);
      for (const Mat2& L : s.metric.metric.logG) ASSERT_TRUE(L.allFinite()) << path;
      if (!s.constraints.constraints.lengths.empty()) EXPECT_LT(s.metric.energy_final, s.metric.energy_initial) << path;
      std::printf("  %s: %zu faces, curves+sizing %d iterations %.2f s (%s)\n", path.c_str(), lm.mesh.n_faces(),
                  s.metric.iterations, s.metric.time_s, statusCodeName(s.metric.status.code));
    }
  }
  EXPECT_GE(covered, 3);  // the three example meshes at least
}

TEST(MetricConstraints, CurveFiniteDifferenceNeighboursLieWithin60DegreesOfTheNormal) {
  // E_Ac's rate term (f(t_n) − f(t))/h_n: its weight is 1/h_n² and its tangential leak |s/h_n| for
  // the offset o = h_n n + s d; the neighbour must satisfy h_n ≥ ½|o| (angle ≤ 60°), otherwise the
  // term is dropped (fandisk had h_n = 1.5e-6 against |o| ≈ 3e-2 before this bound).
  int checked = 0;
  for (const std::string& path : test::testMeshes(test::MeshSet::Small)) {
    LoadMeshResult lm = loadMeshFromFile(path);
    ASSERT_TRUE(lm.status.ok()) << path << ": " << lm.status.message;
    const Geometry geo = geometryOf(lm.mesh);
    Design d;
    d.autos.features = d.autos.boundary = true;
    const MetricConstraintsResult c = buildMetricConstraints(lm.mesh, geo, d);
    ASSERT_TRUE(c.status.ok()) << path << ": " << c.status.message;
    for (const CurveConstraint& cc : c.constraints.curves) {
      if (cc.faceN < 0) continue;
      const Vec2 o = unfoldedCentroidOffset(lm.mesh, geo, cc.face, cc.edgeN);
      EXPECT_NEAR(cc.hN, o.dot(cc.n), 1e-12 * o.norm()) << path << " face " << cc.face;
      EXPECT_GE(cc.hN, 0.5 * o.norm() * (1 - 1e-12)) << path << " face " << cc.face;
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace mf
