// metricConnection (paper Sec. 4.2, App. A): properties that hold for any correct implementation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "connection_test_helpers.h"
#include "connection_test_setup.h"
#include "core/connection/connection_curvature.h"
#include "core/connection/metric_connection.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "test_meshes.h"

namespace {

using namespace mf;

using test::Loaded;
using test::fitOrder;
using test::loadFile;
using test::loadWithGeometry;

// Meshes for the property tests: the Small set (examples always, ../shared/meshes when present).
std::vector<std::string> smallMeshes() { return test::testMeshes(test::MeshSet::Small); }

TEST(MetricConnection, IdentityMetricGivesThetaBarAndIdentityBasis) {
  for (const auto& path : smallMeshes()) {
    SCOPED_TRACE(path);
    Loaded L = loadFile(path);
    Metric metric;
    metric.logG.assign(L.mesh.n_faces(), Mat2::Zero());
    ConnectionResult r = metricConnection(L.mesh, L.geo, metric);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    ASSERT_EQ(r.connection.angle.size(), L.mesh.n_edges());
    ASSERT_EQ(r.connection.toBasis.size(), L.mesh.n_faces());
    // Every G is exactly I (see metric_connection.h), so the 1-form vanishes identically; 1e-12
    // leaves room only for a few roundings, far below any real metric correction.
    for (std::size_t e = 0; e < L.mesh.n_edges(); ++e) ASSERT_NEAR(r.connection.angle[e], L.geo.thetaBar[e], 1e-12);
    for (const Mat2& B : r.connection.toBasis) ASSERT_LE((B - Mat2::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(r.maxCorrection, 0.0);
  }
}

TEST(MetricConnection, BasisIsGOrthonormal) {
  for (const auto& path : smallMeshes()) {
    SCOPED_TRACE(path);
    Loaded L = loadFile(path);
    const Metric metric = test::smoothRandomMetric(L.geo, 3, 1.0);
    ConnectionResult r = metricConnection(L.mesh, L.geo, metric);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    for (std::size_t t = 0; t < L.mesh.n_faces(); ++t) {
      const Mat2 G = r.connection.toBasis[t], g = expSym(metric.logG[t]);
      const Mat2 Binv = G.inverse();  // B_t = B̄_t G⁻¹: columns are the basis vectors in B̄ coordinates
      // B_tᵀ g B_t = I up to rounding amplified by cond(g) ≤ e^{2·|logG|} (|logG| ≲ 3 here).
      ASSERT_LE((Binv.transpose() * g * Binv - Mat2::Identity()).cwiseAbs().maxCoeff(), 1e-10);
      ASSERT_LE((G - G.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// The closed form of App. A and a 20-point Gauss–Legendre rule integrate the same smooth integrand
// (the denominator det G(s) > 0 on the segment); Gauss-40 is exact to rounding for such rational
// functions unless a root of det G comes close to the segment, so 1e-10 is a safe bound while a wrong
// case formula would show up at O(correction) ≈ 1e-2.
TEST(MetricConnection, ClosedFormMatchesGaussQuadrature) {
  long nonSeries = 0, cases[kRationalCaseCount] = {};
  for (const auto& path : smallMeshes()) {
    SCOPED_TRACE(path);
    Loaded L = loadFile(path);
    for (double amplitude : {0.3, 1.5}) {
      const Metric metric = test::smoothRandomMetric(L.geo, 17, amplitude, 3.0);
      ConnectionResult cf = metricConnection(L.mesh, L.geo, metric);
      ConnectionOptions qo;
      qo.quadrature_points = 40;  // 20 points reach only ~1e-10 on a few near-root segments (dragon, wasm run)
      ConnectionResult gq = metricConnection(L.mesh, L.geo, metric, qo);
      ASSERT_TRUE(cf.status.ok()) << cf.status.message;
      ASSERT_TRUE(gq.status.ok()) << gq.status.message;
      double maxDiff = 0;
      for (std::size_t e = 0; e < L.mesh.n_edges(); ++e)
        maxDiff = std::max(maxDiff, std::abs(cf.connection.angle[e] - gq.connection.angle[e]));
      EXPECT_LE(maxDiff, 1e-10) << "amplitude " << amplitude;
      EXPECT_GT(cf.maxCorrection, 1e-6);  // the metric is not trivial
      for (int k = 0; k < kRationalCaseCount; ++k) cases[k] += cf.segmentCases[k];
      for (int k = 1; k < kRationalCaseCount; ++k) nonSeries += cf.segmentCases[k];
    }
  }
  std::printf("[cases] series %ld log %ld atanh %ld atan %ld double-root %ld\n", cases[0], cases[1], cases[2],
              cases[3], cases[4]);
  // On a mesh 4ac − b² ≤ 0 always (rational_integral.h): the Δ < 0 branches and the double root
  // are what meshes can reach; the Δ > 0 branch is covered by RationalIntegral.MatchesCompositeGauss….
  EXPECT_GT(nonSeries, 0) << "the closed-form (non-series) branches were never exercised on a mesh";
  EXPECT_GT(cases[static_cast<int>(RationalCase::Log)], 0);
  EXPECT_EQ(cases[static_cast<int>(RationalCase::Atan)], 0) << "4ac - b^2 > 0 is impossible for SPD segments";
}

// A constant metric on a flat grid: the same world tensor g, written in each face's frame. The
// metric is flat and every G_e equals G_t, so the 1-form and the alignment vanish and the connection
// is exactly θ̄ (to rounding of the log/exp round trip, ~1e-15 relative), with zero holonomy.
TEST(MetricConnection, ConstantMetricOnFlatGridIsThetaBarWithZeroHolonomy) {
  Loaded L = loadWithGeometry(test::planarGrid(12));
  Mat2 gw;
  gw << 3.0, 1.0, 1.0, 0.5;
  const Metric metric = test::planarMetric(L.geo, [&](Vec2) { return gw; });
  ConnectionResult r = metricConnection(L.mesh, L.geo, metric);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  for (std::size_t e = 0; e < L.mesh.n_edges(); ++e) EXPECT_NEAR(r.connection.angle[e], L.geo.thetaBar[e], 1e-12);
  ConnectionCurvatureResult k = connectionCurvature(L.mesh, L.geo, r.connection);
  ASSERT_TRUE(k.status.ok());
  for (auto v : L.mesh.vertices())
    if (!L.geo.boundaryVertex[v.idx()]) EXPECT_NEAR(k.curvature[v.idx()], 0.0, 1e-12);
}

// A flat metric pulled back by φ(x, y) = (x + 0.3 sin 2y, y + 0.2 x² + 0.1 sin 3x) (det J ≥ 0.58):
// g = JᵀJ at each centroid. The exact Levi-Civita transport is known: fields J⁻¹c are parallel, so
// the rotation taking face t's basis coordinates to world coordinates after φ is
// U_t = J(c_t) Q_t G_t⁻¹ (orthogonal), and the exact transport angle across e is arg U_f0 − arg U_f1.
// Both the per-edge error and the vertex holonomy (exactly 0 for the smooth metric) must shrink
// under refinement.
TEST(MetricConnection, PulledBackFlatMetricConvergesToExactTransport) {
  auto J = [](const Vec2& x) {
    Mat2 j;
    j << 1, 0.6 * std::cos(2 * x.y()), 0.4 * x.x() + 0.3 * std::cos(3 * x.x()), 1;
    return j;
  };
  std::vector<double> hs, holMax, holMean, edgeMax, holInMax, edgeInMax;
  for (int n : {8, 16, 32, 64}) {
    Loaded L = loadWithGeometry(test::planarGrid(n));
    const Metric metric = test::planarMetric(L.geo, [&](Vec2 x) { Mat2 j = J(x); return Mat2(j.transpose() * j); });
    ConnectionResult r = metricConnection(L.mesh, L.geo, metric);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    // Exact per-edge transport.
    std::vector<double> argU(L.mesh.n_faces());
    for (std::size_t t = 0; t < L.mesh.n_faces(); ++t) {
      const Vec2 c(L.geo.centroid[t].x(), L.geo.centroid[t].y());
      const Mat2 U = J(c) * test::planarFrame(L.geo, static_cast<int>(t)) * r.connection.toBasis[t].inverse();
      argU[t] = std::atan2(U(1, 0), U(0, 0));
    }
    double eMax = 0, eInMax = 0, corrMax = 0;
    for (auto e : L.mesh.edges()) {
      if (L.mesh.is_boundary(e)) continue;
      const int f0 = L.mesh.face_handle(L.mesh.halfedge_handle(e, 0)).idx();
      const int f1 = L.mesh.face_handle(L.mesh.halfedge_handle(e, 1)).idx();
      // A vector at angle φ in B_f0 is at world angle φ + argU_f0 = (φ + θ) + argU_f1.
      const double exact = argU[f0] - argU[f1];
      const double err = std::abs(wrapAngle(r.connection.angle[e.idx()] - exact));
      eMax = std::max(eMax, err);
      bool nearBoundary = false;
      for (int f : {f0, f1})
        for (auto fe : L.mesh.fe_range(L.mesh.face_handle(f))) nearBoundary |= L.mesh.is_boundary(fe);
      if (!nearBoundary) eInMax = std::max(eInMax, err);
      corrMax = std::max(corrMax, std::abs(exact - L.geo.thetaBar[e.idx()]));
    }
    ConnectionCurvatureResult k = connectionCurvature(L.mesh, L.geo, r.connection);
    ASSERT_TRUE(k.status.ok());
    double mx = 0, mxIn = 0, sum = 0;
    int count = 0;
    for (auto v : L.mesh.vertices()) {
      if (L.geo.boundaryVertex[v.idx()]) continue;
      mx = std::max(mx, std::abs(k.curvature[v.idx()]));
      bool nearBoundary = false;
      for (auto vv : L.mesh.vv_range(v)) nearBoundary |= L.geo.boundaryVertex[vv.idx()];
      if (!nearBoundary) mxIn = std::max(mxIn, std::abs(k.curvature[v.idx()]));
      sum += std::abs(k.curvature[v.idx()]);
      ++count;
    }
    hs.push_back(1.0 / n);
    holMax.push_back(mx);
    holMean.push_back(sum / count);
    edgeMax.push_back(eMax);
    holInMax.push_back(mxIn);
    edgeInMax.push_back(eInMax);
    std::printf("[flat pull-back] n=%d  holonomy max %.3e mean %.3e  edge error max %.3e (away from boundary %.3e; exact correction max %.3e); holonomy max away from boundary %.3e\n", n, mx, sum / count, eMax, eInMax, corrMax, mxIn);
  }
  const double oMax = fitOrder(hs, holMax), oMean = fitOrder(hs, holMean), oEdge = fitOrder(hs, edgeMax);
  const double oInMax = fitOrder(hs, holInMax), oInEdge = fitOrder(hs, edgeInMax);
  std::printf("[flat pull-back] orders: holonomy max %.2f mean %.2f, edge error %.2f; away from boundary: holonomy max %.2f, edge error %.2f\n",
              oMax, oMean, oEdge, oInMax, oInEdge);
  // Measured (grids 8..64): edge error max order 1.00, 2.99 away from the boundary; holonomy max
  // 1.99 (3.88 away from the boundary), mean 2.99. Why those bounds:
  //  * A face with one boundary edge extrapolates that midpoint's G so that the interpolant's
  //    centroid value is G_t (exact for a linear G): that midpoint value is O(h²) accurate instead of
  //    the interior's O(h²) from both sides, so the interpolant's gradient there is O(h) wrong — the
  //    half-dual-edge integral (length O(h)) errs by O(h²), hence holonomy max order ≥ 2 − slack and
  //    mean ≥ 3 − slack (those vertices are O(h) of all). The two grid corner faces (two boundary
  //    edges) keep G_t at both: an O(h) error in G there, so the edge error max stays order 1.
  //  * Inside, g_e is second-order accurate at midpoints, the CR gradient first order, so a half-dual-
  //    edge integral (size O(h)) has an error O(h²)·O(h) = O(h³); a vertex loop is at least as good.
  // The bounds leave ~0.2–0.5 of slack below the measured orders against noise in a 4-point fit.
  EXPECT_GE(oEdge, 0.8);
  EXPECT_GE(oMax, 1.7);
  EXPECT_GE(oMean, 2.6);
  EXPECT_GE(oInEdge, 2.5);
  EXPECT_GE(oInMax, 3.0);
  EXPECT_LT(holInMax.back(), 1e-6);  // measured 3.9e-8 at n = 64, against exact corrections ~7e-3
}

// A curved pulled-back metric: the graph z = f(x, y), g = I + ∇f ∇fᵀ, Gaussian curvature
// K = (f_xx f_yy − f_xy²)/(1 + |∇f|²)² (> 0 for the paraboloid, < 0 for the saddle). The holonomy at
// an interior vertex approximates ∫K dA_g over its dual cell ≈ K(v) Σ_{t∋v} |t| √det g_t / 3. This
// fixes the sign conventions: a flipped 1-form or a correction applied from f1 to f0 flips the sign.
TEST(MetricConnection, CurvedPulledBackMetricHolonomyIsGaussianCurvature) {
  struct Surface { const char* name; double fx, fy; };
  for (int which = 0; which < 2; ++which) {
    std::vector<double> hs, relErr;
    for (int n : {10, 20, 40}) {
      Loaded L = loadWithGeometry(test::planarGrid(n, -0.5, 1.0));
      const double kappa = 1.5;
      auto grad = [&](const Vec2& x) {
        return which == 0 ? Vec2(kappa * x.x(), kappa * x.y()) : Vec2(kappa * x.y(), kappa * x.x());
      };
      auto K = [&](const Vec2& x) {
        const double q = 1 + grad(x).squaredNorm();
        return (which == 0 ? kappa * kappa : -kappa * kappa) / (q * q);
      };
      const Metric metric = test::planarMetric(L.geo, [&](Vec2 x) {
        const Vec2 d = grad(x);
        return Mat2(Mat2::Identity() + d * d.transpose());
      });
      ConnectionResult r = metricConnection(L.mesh, L.geo, metric);
      ASSERT_TRUE(r.status.ok()) << r.status.message;
      ConnectionCurvatureResult kr = connectionCurvature(L.mesh, L.geo, r.connection);
      VertexData<double> dualArea(L.mesh.n_vertices(), 0);
      for (auto f : L.mesh.faces()) {
        const double ag = L.geo.area[f.idx()] * std::sqrt(expSym(metric.logG[f.idx()]).determinant()) / 3;
        for (auto v : f.vertices()) dualArea[v.idx()] += ag;
      }
      // Per vertex the density error does not vanish (the CR interpolant's gradient jumps across
      // the half edges inside a dual cell contribute O(h²), as much as K·|cell|), but those jumps
      // telescope: Σ_v over a region is the loop integral of ω around the region's boundary, whose
      // error is O(h) (∇G of the interpolant is O(h) accurate) — so the region sum must converge.
      double regionHol = 0, regionK = 0, num = 0, den = 0;
      for (auto v : L.mesh.vertices()) {
        if (L.geo.boundaryVertex[v.idx()]) continue;
        const auto p = L.mesh.point(v);
        const double expected = K(Vec2(p[0], p[1])) * dualArea[v.idx()];
        num += std::abs(kr.curvature[v.idx()] - expected);
        den += std::abs(expected);
        if (std::max(std::abs(p[0]), std::abs(p[1])) <= 0.3 + 1e-9) {
          regionHol += kr.curvature[v.idx()];
          regionK += expected;
        }
      }
      hs.push_back(1.0 / n);
      relErr.push_back(std::abs(regionHol - regionK) / std::abs(regionK));
      std::printf("[curved %s] n=%d region: holonomy %.6f, integral of K %.6f (rel. error %.2e); per-vertex mean rel. error %.2e\n",
                  which ? "saddle" : "paraboloid", n, regionHol, regionK, relErr.back(), num / den);
    }
    // The region sum is the loop integral of the interpolated 1-form around the region boundary: ∇G is
    // O(h) accurate there and the dual-area quadrature of ∫K is O(h²), so order ≥ 1 is guaranteed;
    // measured 1.94 (paraboloid) and 1.92 (saddle), relative errors 4.3e-4 and 9.7e-4 at n = 40.
    // A sign error anywhere would give a relative error near 2, not → 0.
    EXPECT_GE(fitOrder(hs, relErr), 1.5);
    EXPECT_LT(relErr.back(), 3e-3);
  }
}

// Σ_v curvature = Σ_v angleDefect = 2πχ: each edge's correction enters its two endpoints with
// opposite signs, so only rounding separates them (|Σ| of ~E corrections of size ≤ 1: E·ε ≪ 1e-9).
TEST(MetricConnection, GaussBonnetHoldsForRandomSmoothMetrics) {
  for (const auto& path : smallMeshes()) {
    SCOPED_TRACE(path);
    Loaded L = loadFile(path);
    const Metric metric = test::smoothRandomMetric(L.geo, 5, 1.2, 2.0);
    ConnectionResult r = metricConnection(L.mesh, L.geo, metric);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    ConnectionCurvatureResult k = connectionCurvature(L.mesh, L.geo, r.connection);
    ASSERT_TRUE(k.status.ok());
    const long chi = static_cast<long>(L.mesh.n_vertices()) - static_cast<long>(L.mesh.n_edges()) +
                     static_cast<long>(L.mesh.n_faces());
    EXPECT_NEAR(k.total, 2 * kPi * chi, 1e-9);
    EXPECT_GT(r.maxCorrection, 1e-6);
  }
}

// connectionCurvature's orientation signs: at an interior vertex, K_v ≡ Σ of the transport angles
// met walking counter-clockwise around v (mod 2π). Walk: h → opposite(prev(h)) turns CCW around
// from_vertex(h) (face(h) lies to the left of h); crossing edge(h) goes face(opposite(h)) → face(h).
TEST(MetricConnection, CurvatureIsTheCounterClockwiseTransportSum) {
  Loaded L = loadFile(test::examplesDir() + "/bob_small.obj");
  const Metric metric = test::smoothRandomMetric(L.geo, 9, 1.0);
  ConnectionResult r = metricConnection(L.mesh, L.geo, metric);
  ASSERT_TRUE(r.status.ok());
  ConnectionCurvatureResult k = connectionCurvature(L.mesh, L.geo, r.connection);
  for (auto v : L.mesh.vertices()) {
    if (L.geo.boundaryVertex[v.idx()]) continue;
    auto h0 = L.mesh.halfedge_handle(v);
    auto h = h0;
    double sum = 0;
    do {
      const int from = L.mesh.face_handle(L.mesh.opposite_halfedge_handle(h)).idx();
      sum += transportAngle(L.mesh, r.connection.angle, L.mesh.edge_handle(h).idx(), from);
      h = L.mesh.opposite_halfedge_handle(L.mesh.prev_halfedge_handle(h));
    } while (h != h0);
    EXPECT_NEAR(wrapAngle(sum - k.curvature[v.idx()]), 0.0, 1e-9) << "vertex " << v.idx();
  }
}

TEST(MetricConnection, BadInputGivesAClearStatus) {
  Loaded L = loadFile(test::examplesDir() + "/cube.obj");
  const std::size_t nF = L.mesh.n_faces();
  Metric m;
  m.logG.assign(nF - 1, Mat2::Zero());
  auto r = metricConnection(L.mesh, L.geo, m);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("metric"), std::string::npos);

  m.logG.assign(nF, Mat2::Zero());
  m.logG[3](0, 0) = std::nan("");
  r = metricConnection(L.mesh, L.geo, m);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("face 3"), std::string::npos);

  m.logG.assign(nF, Mat2::Zero());
  m.logG[5](0, 1) = 0.5;  // not symmetric
  r = metricConnection(L.mesh, L.geo, m);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("symmetric"), std::string::npos);

  m.logG.assign(nF, Mat2::Zero());
  ConnectionOptions badGuard;
  badGuard.max_gradient_ratio = -1;
  r = metricConnection(L.mesh, L.geo, m, badGuard);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("max_gradient_ratio"), std::string::npos);

  m.logG.assign(nF, Mat2::Zero());
  m.logG[2] << 1e4, 0, 0, 1e4;
  r = metricConnection(L.mesh, L.geo, m);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);

  m.logG.assign(nF, Mat2::Zero());
  ConnectionOptions o;
  o.quadrature_points = -1;
  r = metricConnection(L.mesh, L.geo, m, o);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);

  Geometry wrong = L.geo;
  wrong.thetaBar.pop_back();
  r = metricConnection(L.mesh, wrong, m);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);

  Mesh empty;
  r = metricConnection(empty, Geometry{}, Metric{});
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
}

}  // namespace
