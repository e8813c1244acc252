// The g-connection as the field stage uses it (paper Sec. 4.2–4.3): the sliver guard, and an
// inverse-design test (a known smooth frame field is reproduced from a few of its directions).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "connection_test_helpers.h"
#include "connection_test_setup.h"
#include "core/connection/connection_curvature.h"
#include "core/connection/metric_connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "test_meshes.h"

namespace {

using namespace mf;

using test::Loaded;
using test::fitOrder;
using test::loadFile;
using test::loadWithGeometry;

// The Jacobian of the smooth map φ(x, y) = (x + 0.3 sin 2y, y + 0.2x² + 0.1 sin 3x) of the unit
// square (det J ≥ 0.58 there): g = JᵀJ is flat, and the frame J⁻¹ (columns J⁻¹e_x, J⁻¹e_y) is
// g-orthonormal and parallel in g (φ maps it to the constant frame of the plane).
Mat2 jacobian(const Vec2& x) {
  Mat2 j;
  j << 1, 0.6 * std::cos(2 * x.y()), 0.4 * x.x() + 0.3 * std::cos(3 * x.x()), 1;
  return j;
}

Metric pulledBack(const Geometry& geo) {
  return test::planarMetric(geo, [](Vec2 x) { const Mat2 j = jacobian(x); return Mat2(j.transpose() * j); });
}

Vec2 centroid2(const Geometry& geo, int t) { return {geo.centroid[t].x(), geo.centroid[t].y()}; }

// Exact per-edge transport of the pulled-back flat metric (as in metric_connection_test.cpp): a vector
// at angle φ in B_f0 is at world-image angle φ + argU_f0, U_t = J Q_t G_t⁻¹ (a rotation).
std::vector<double> exactTransportError(const Loaded& L, const Connection& c, double* exactMax) {
  std::vector<double> argU(L.mesh.n_faces());
  for (std::size_t t = 0; t < L.mesh.n_faces(); ++t) {
    const Mat2 U = jacobian(centroid2(L.geo, int(t))) * test::planarFrame(L.geo, int(t)) * c.toBasis[t].inverse();
    argU[t] = std::atan2(U(1, 0), U(0, 0));
  }
  std::vector<double> err(L.mesh.n_edges(), 0);
  *exactMax = 0;
  for (auto e : L.mesh.edges()) {
    if (L.mesh.is_boundary(e)) continue;
    const int f0 = L.mesh.face_handle(L.mesh.halfedge_handle(e, 0)).idx();
    const int f1 = L.mesh.face_handle(L.mesh.halfedge_handle(e, 1)).idx();
    const double exact = argU[f0] - argU[f1];
    err[e.idx()] = std::abs(wrapAngle(c.angle[e.idx()] - exact));
    *exactMax = std::max(*exactMax, std::abs(wrapAngle(exact - L.geo.thetaBar[e.idx()])));
  }
  return err;
}

// On well-shaped meshes with a smooth metric the sliver guard must never act (so every accuracy
// result of metric_connection_test.cpp holds with it on).
TEST(SliverGuard, NeverActsOnWellShapedMeshes) {
  for (int n : {8, 16, 32, 64}) {
    Loaded L = loadWithGeometry(test::planarGrid(n));
    ConnectionResult r = metricConnection(L.mesh, L.geo, pulledBack(L.geo));
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_EQ(r.guardedFaces, 0) << "grid " << n;
  }
  for (const char* name : {"spot.obj", "cube.obj"}) {
    Loaded L = loadWithGeometry(loadMeshFromFile(test::examplesDir() + "/" + name));
    ConnectionResult r = metricConnection(L.mesh, L.geo, test::smoothRandomMetric(L.geo, 3, 1.0, 1.5));
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    // spot's min angle is 10.2°; a smooth metric of wavelength ≫ h gives no noise to amplify.
    EXPECT_EQ(r.guardedFaces, 0) << name;
  }
}

// A 16×16 grid with one cap (a vertex moved to within δ of the opposite edge: angles 0.25°, 0.25°,
// 179.5°) and two needles (a vertex moved to within δ' of a neighbour: 0.25° at the far corner), in
// the pulled-back flat metric, whose exact transport is known. Without the guard the CR gradient on
// the slivers is O(|∇G| H / h_min) and their edges' transport is off by a large angle; with it the
// sliver's gradient is at most κ Q_t ≈ κ |∇G|, so a half-dual-edge integral is at most ~κ times
// the size of a regular one: each edge's error is below (κ + 1) · (the largest exact correction of
// any edge of the mesh), the first term for the guarded half edge, the second for the other half.
TEST(SliverGuard, BoundsTheTransportErrorOnSlivers) {
  const int n = 16;
  const double tan025 = std::tan(0.25 * kPi / 180);
  const double dCap = 0.5 * tan025 / n;  // height over the half-length 0.5/n of the opposite edge
  const double dNeedle = tan025 / n;     // short edge seen from a corner ~1/n away
  Loaded L = loadWithGeometry(test::displacedPlanarGrid(n, [&](int i, int j, Vec2 p) {
    if (i == 4 && j == 4) return Vec2(5.0 / n - dCap, 4.5 / n);
    if (i == 11 && j == 11) return Vec2(12.0 / n - dNeedle, 11.0 / n);
    return p;
  }));
  double minAngleDeg = 180;
  for (auto h : L.mesh.halfedges())
    if (!L.mesh.is_boundary(h)) minAngleDeg = std::min(minAngleDeg, L.geo.cornerAngle[h.idx()] * 180 / kPi);
  ASSERT_LT(minAngleDeg, 0.3);
  const Metric metric = pulledBack(L.geo);
  ConnectionOptions off;
  off.max_gradient_ratio = 0;
  ConnectionResult guarded = metricConnection(L.mesh, L.geo, metric);
  ConnectionResult raw = metricConnection(L.mesh, L.geo, metric, off);
  ASSERT_TRUE(guarded.status.ok() && raw.status.ok());
  double exactMax = 0;
  const std::vector<double> eGuarded = exactTransportError(L, guarded.connection, &exactMax);
  const std::vector<double> eRaw = exactTransportError(L, raw.connection, &exactMax);
  const double maxGuarded = *std::max_element(eGuarded.begin(), eGuarded.end());
  const double maxRaw = *std::max_element(eRaw.begin(), eRaw.end());
  const double bound = (kDefaultMaxGradientRatio + 1) * exactMax;
  std::printf("[slivers] min angle %.3f deg; guarded faces %ld; transport error max: guarded %.3e, unguarded %.3e "
              "(bound %.3e = (kappa+1) x largest exact correction %.3e); max correction guarded %.3e, unguarded %.3e rad\n",
              minAngleDeg, guarded.guardedFaces, maxGuarded, maxRaw, bound, exactMax, guarded.maxCorrection,
              raw.maxCorrection);
  EXPECT_GT(guarded.guardedFaces, 0);
  EXPECT_LE(guarded.guardedFaces, 6);  // only the three slivers (and at most their neighbours)
  EXPECT_LT(maxGuarded, bound);
  EXPECT_GT(maxRaw, bound);            // the guard is what bounds it
  // Gauss–Bonnet is untouched by the guard (it changes per-halfedge values only).
  ConnectionCurvatureResult k = connectionCurvature(L.mesh, L.geo, guarded.connection);
  EXPECT_NEAR(k.total, 2 * kPi * 1, 1e-9);
}

// Inverse design: the frame J⁻¹ of a smooth map (above) is the smoothest g-orthonormal field of the
// flat metric g = JᵀJ. Given g and the direction J⁻¹e_x on ONE face (the centre), the N = 4 field
// must reproduce J⁻¹e_x on every other face. Tolerance: the field's angle error e solves a discrete
// Laplace equation (the smoothness term's normal equations) driven by the connection's per-edge error
// ε: e ~ Σ over a path of ε, i.e. (1/h)·O(h³) = O(h²) from the interior edges, and O(h²) from the
// faces along the boundary (their holonomy is O(h²), metric_connection_test.cpp); only the two corner
// faces (two boundary edges, G_t kept) carry an O(h) error, which stays local. So: order ≥ 1.7 (2
// less fit noise) away from the boundary, with max ≤ C h² there (C = 0.5 is ~3× the measured 0.16),
// and order ≥ 0.8 for the maximum over all faces.
TEST(InverseDesign, FrameOfASmoothMapIsReproducedFromOneDirection) {
  std::vector<double> hs, errMax, errMean, errIn;
  for (int n : {8, 16, 32, 64}) {
    Loaded L = loadWithGeometry(test::planarGrid(n));
    const Metric metric = pulledBack(L.geo);
    ConnectionResult c = metricConnection(L.mesh, L.geo, metric);
    ASSERT_TRUE(c.status.ok()) << c.status.message;
    auto target = [&](int t) {  // J⁻¹e_x in B̄_t coordinates
      const Mat2 Jinv = jacobian(centroid2(L.geo, t)).inverse();
      return Vec2(test::planarFrame(L.geo, t).transpose() * Jinv.col(0));
    };
    int centre = 0;
    double best = 1e9;
    for (std::size_t t = 0; t < L.mesh.n_faces(); ++t) {
      const double d = (centroid2(L.geo, int(t)) - Vec2(0.5, 0.5)).norm();
      if (d < best) best = d, centre = int(t);
    }
    FieldOptions fo;
    fo.symmetry = 4;
    FieldResult f = solveField(L.mesh, L.geo, c.connection, {DirectionConstraint{centre, target(centre).normalized(), 1}}, fo);
    ASSERT_TRUE(f.status.ok()) << f.status.message;
    EXPECT_EQ(f.field.indexSum, 4);  // χ = 1 for the square
    double mx = 0, sum = 0, mxIn = 0;
    for (std::size_t t = 0; t < L.mesh.n_faces(); ++t) {
      if (int(t) == centre) continue;
      const Vec2 u = c.connection.toBasis[t] * target(int(t));  // in B_t
      const double e = std::abs(wrapAngle(4 * (f.field.angle[t] - std::atan2(u.y(), u.x())))) / 4;
      mx = std::max(mx, e);
      sum += e;
      const Vec2 x = centroid2(L.geo, int(t));
      if (std::min({x.x(), x.y(), 1 - x.x(), 1 - x.y()}) > 0.2) mxIn = std::max(mxIn, e);
    }
    std::printf("[inverse design] n=%d  interior (distance > 0.2 from the boundary) max %.3e\n", n, mxIn);
    hs.push_back(1.0 / n);
    errIn.push_back(mxIn);
    errMax.push_back(mx);
    errMean.push_back(sum / (L.mesh.n_faces() - 1));
    std::printf("[inverse design] n=%d  g-angle error to J^-1 e_x: max %.3e mean %.3e rad\n", n, mx, errMean.back());
  }
  const double oMax = fitOrder(hs, errMax), oMean = fitOrder(hs, errMean), oIn = fitOrder(hs, errIn);
  std::printf("[inverse design] orders: max %.2f mean %.2f interior max %.2f\n", oMax, oMean, oIn);
  EXPECT_GE(oMax, 0.8);
  EXPECT_GE(oMean, 1.7);
  EXPECT_GE(oIn, 1.7);
  for (std::size_t i = 0; i < hs.size(); ++i) EXPECT_LT(errIn[i], 0.5 * hs[i] * hs[i]);
  EXPECT_LT(errMax.back(), 2e-3);  // measured 1.0e-3 at n = 64 (corner faces)
}

}  // namespace
