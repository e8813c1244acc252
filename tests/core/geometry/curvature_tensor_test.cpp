// Per-face curvature tensor (Cohen-Steiner & Morvan normal cycle): exact on cylinder grids,
// convergent on spheres and a saddle, sane on every small test mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/geometry/curvature_tensor.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "mesh_builders.h"
#include "test_meshes.h"

namespace mf {
namespace {

Vec3 world(const Geometry& g, int t, const Vec2& d) { return d.x() * g.e1[t] + d.y() * g.e2[t]; }

TEST(CurvatureTensor, CylinderGridIsExact) {
  // On a cylinder grid every quad is a planar rectangle, so only the axial edges bend, by
  // exactly Δθ, and each triangle holds one of them: T = Δθ/(2R sin(Δθ/2)) ẑẑᵀ on every face,
  // boundary faces included. So kmin = 0 along the axis and kmax = Δθ/(2R sin(Δθ/2)) around it,
  // to rounding; the error to 1/R is (Δθ)²/24 + O(Δθ⁴) and shrinks 4× per doubling of nTheta.
  const double R = 1.3;
  double previous = 1;
  for (int nTheta : {16, 32, 64}) {
    Mesh mesh = test::cylinder(R, 2.0, nTheta, 8);
    GeometryResult r = computeGeometry(mesh);
    ASSERT_TRUE(r.status.ok());
    const Geometry& g = r.geometry;
    const double dTheta = 2 * kPi / nTheta, exact = dTheta / (2 * R * std::sin(dTheta / 2));
    double worst = 0;
    for (std::size_t t = 0; t < g.curvature.size(); ++t) {
      const PrincipalCurvature& pc = g.curvature[t];
      EXPECT_NEAR(pc.kmin, 0, 1e-12);
      EXPECT_NEAR(pc.kmax, exact, 1e-12);
      EXPECT_NEAR(std::abs(world(g, t, pc.dmin).z()), 1, 1e-12) << "kmin direction along the axis";
      EXPECT_NEAR(world(g, t, pc.dmax).z(), 0, 1e-9);
      worst = std::max(worst, std::abs(pc.kmax * R - 1));
    }
    EXPECT_NEAR(worst, exact * R - 1, 1e-12);
    EXPECT_NEAR(worst, dTheta * dTheta / 24, 7 * std::pow(dTheta, 4) / 5760 * 1.01);  // series of x/sin x
    EXPECT_LT(worst, previous / 3.5);
    previous = worst;
  }
}

TEST(CurvatureTensor, SphereConvergesToOneOverR) {
  // Icosphere of radius R, h the mean edge length. For a mesh inscribed in the sphere,
  // β(e) = (distance between the circumcentres of the two faces)/R + O(h³/R³), and over one triangle
  // Σ_e |e|·(its circumcentric half dual) ēēᵀ = |t|·I exactly (the cotangent identity), so the
  // estimator is isotropic 1/R up to (i) the mismatch between a face's own half dual edges and its
  // neighbours', first order in the variation of triangle shape across the ring, which on a
  // subdivision mesh is O(h/R) away from the 12 valence-5 vertices, and (ii) projecting the ring's
  // edges, tilted by O(h/R), onto the face plane: O((h/R)²). Hence the mean error is O(h/R) with a
  // constant of order 0.1 (the variation of shape), and we require mean |kR − 1| <= 0.5·h/R. Near
  // the valence-5 vertices the ring stays irregular at every level, so the worst face does not
  // converge with a one-ring B (a known limit of one-ring estimators; the Cohen-Steiner–Morvan bound
  // is for a fixed B as h → 0: use rings > 1 on fine meshes); we bound it by the first-order term
  // with C = 1, |kR − 1| <= h/R, which holds while h/R > 0.05, and require both errors to shrink
  // with each subdivision.
  const double R = 2.0;
  double previousMax = 1, previousMean = 1;
  for (int level : {1, 2, 3, 4}) {
    Mesh mesh = test::icosphere(R, level);
    GeometryResult r = computeGeometry(mesh);
    ASSERT_TRUE(r.status.ok());
    const Geometry& g = r.geometry;
    double worst = 0, mean = 0;
    for (const auto& pc : g.curvature) {
      worst = std::max({worst, std::abs(pc.kmin * R - 1), std::abs(pc.kmax * R - 1)});
      mean += std::abs(pc.kmin * R - 1) + std::abs(pc.kmax * R - 1);
    }
    mean /= 2.0 * static_cast<double>(g.curvature.size());
    const double h = g.meanEdgeLength;
    std::printf("[sphere] level %d, h/R = %.4f, |kR - 1| max %.5f mean %.5f\n", level, h / R, worst, mean);
    EXPECT_LE(mean, 0.5 * h / R);
    EXPECT_LE(worst, 1.0 * h / R);
    EXPECT_LT(mean, previousMean);
    EXPECT_LT(worst, previousMax);
    previousMean = mean;
    previousMax = worst;
  }
}

TEST(CurvatureTensor, InsideOutSphereIsNegative) {
  // Reversing the orientation flips the normals: both curvatures change sign.
  Mesh sphere = test::icosphere(1, 2);
  std::vector<Vec3> p;
  std::vector<std::array<int, 3>> f;
  for (auto v : sphere.vertices()) p.emplace_back(sphere.point(v)[0], sphere.point(v)[1], sphere.point(v)[2]);
  for (auto fh : sphere.faces()) {
    std::array<int, 3> t;
    int i = 0;
    for (auto v : sphere.fv_range(fh)) t[i++] = v.idx();
    f.push_back({t[0], t[2], t[1]});
  }
  Mesh inverted = test::makeMesh(p, f);
  GeometryResult r = computeGeometry(inverted);
  ASSERT_TRUE(r.status.ok());
  for (const auto& pc : r.geometry.curvature) {
    EXPECT_LT(pc.kmax, 0);
    EXPECT_LE(pc.kmin, pc.kmax);
  }
}

TEST(CurvatureTensor, SaddleHasOppositeCurvaturesAlongTheAxes) {
  // z = (x² − y²)/2 with the upward normal: the surface bends toward the normal along x (kmin = −1,
  // the sign convention makes a sphere with outward normals positive) and away from it along y
  // (kmax = +1). k depends on x², y² only, so on the faces within ρ <= h of the origin the exact
  // values differ from ∓1 by O(ρ²) (at most 2h² here); the estimator's error is first order in h
  // (as for the sphere), so we require max error <= C·h with C = 1, and that it shrinks with
  // refinement (on this regular grid it is in fact O(h²): 4× per halving).
  double previous = 10;
  for (int n : {16, 32, 64}) {
    Mesh mesh = test::planarGrid(2, 2, n, n);
    for (auto v : mesh.vertices()) {
      auto q = mesh.point(v);
      const double x = q[0] - 1, y = q[1] - 1;
      mesh.set_point(v, Mesh::Point(x, y, 0.5 * (x * x - y * y)));
    }
    GeometryResult r = computeGeometry(mesh);
    ASSERT_TRUE(r.status.ok());
    const Geometry& g = r.geometry;
    const double h = 2.0 / n;
    double worst = 0;
    for (std::size_t t = 0; t < g.curvature.size(); ++t) {
      if (g.centroid[t].head<2>().norm() > h) continue;
      const PrincipalCurvature& pc = g.curvature[t];
      worst = std::max({worst, std::abs(pc.kmax - 1), std::abs(pc.kmin + 1)});
      EXPECT_GT(std::abs(world(g, t, pc.dmax).y()), 0.99) << "kmax along y";
      EXPECT_GT(std::abs(world(g, t, pc.dmin).x()), 0.99) << "kmin along x";
    }
    std::printf("[saddle] n = %d, h = %.4f, max error near the origin = %.5f\n", n, h, worst);
    EXPECT_LE(worst, 1.0 * h);
    EXPECT_LT(worst, previous);
    previous = worst;
  }
}

TEST(CurvatureTensor, SaneOnEverySmallMesh) {
  // Finite, ordered curvatures and unit orthogonal directions on real meshes (slivers, CAD creases).
  for (const auto& path : test::testMeshes(test::MeshSet::Small)) {
    SCOPED_TRACE(path);
    LoadMeshResult loaded = loadMeshFromFile(path);
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    GeometryResult r = computeGeometry(loaded.mesh);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    int bad = 0;
    for (const auto& pc : r.geometry.curvature) {
      bad += !(std::isfinite(pc.kmin) && std::isfinite(pc.kmax) && pc.kmin <= pc.kmax &&
               std::abs(pc.dmin.norm() - 1) < 1e-9 && std::abs(pc.dmax.norm() - 1) < 1e-9 &&
               std::abs(pc.dmin.dot(pc.dmax)) < 1e-9);
    }
    EXPECT_EQ(bad, 0);
  }
}

TEST(CurvatureTensor, RefusesBadRings) {
  Mesh mesh = test::icosphere(1, 1);
  GeometryResult r = computeGeometry(mesh);
  ASSERT_TRUE(r.status.ok());
  CurvatureTensorOptions o;
  o.rings = 0;
  EXPECT_EQ(computeCurvatureTensor(mesh, r.geometry, o).status.code, StatusCode::InvalidInput);
  o.rings = 2;
  CurvatureTensorResult wide = computeCurvatureTensor(mesh, r.geometry, o);
  ASSERT_TRUE(wide.status.ok());
  for (const auto& pc : wide.curvature) EXPECT_GT(pc.kmin, 0);
}

}  // namespace
}  // namespace mf
