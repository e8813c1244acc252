// Per-face curvature tensor (Cohen-Steiner & Morvan normal cycle): exact on cylinder grids,
// convergent on spheres and a saddle, sane on every small test mesh; the geodesic ball computed
// in a spatial order gives the ball of the definition; the default radius is the design's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <numeric>
#include <vector>

#include "core/design/design.h"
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

// The ball of curvature_tensor.h straight from its definition, in the mesh's own order, with
// OpenMesh's circulators: the faces sharing a vertex with t, then every face sharing a vertex
// with a face already taken whose centroid lies within `radius` of t's. Returns Σ M_f / Σ |f|
// projected onto face t, as (S00, S01, S11) in B̄_t.
std::array<double, 3> referenceBallTensor(const Mesh& mesh, const Geometry& g, int t, double radius) {
  using Mat3 = Eigen::Matrix3d;
  std::vector<char> in(mesh.n_faces(), 0);
  std::vector<int> faces;
  for (auto v : mesh.fv_range(mesh.face_handle(t)))
    for (auto f : mesh.vf_range(v))
      if (!in[f.idx()]) {
        in[f.idx()] = 1;
        faces.push_back(f.idx());
      }
  for (std::size_t q = 0; q < faces.size(); ++q)
    for (auto v : mesh.fv_range(mesh.face_handle(faces[q])))
      for (auto f : mesh.vf_range(v))
        if (!in[f.idx()] && (g.centroid[f.idx()] - g.centroid[t]).norm() <= radius) {
          in[f.idx()] = 1;
          faces.push_back(f.idx());
        }
  Mat3 T = Mat3::Zero();
  double area = 0;
  for (int f : faces) {
    area += g.area[f];
    for (auto h : mesh.fh_range(mesh.face_handle(f))) {
      const int e = mesh.edge_handle(h).idx();
      if (g.boundary[e]) continue;
      const Vec3 d = vertexPosition(mesh, mesh.to_vertex_handle(h)) - vertexPosition(mesh, mesh.from_vertex_handle(h));
      T += (0.5 * g.dihedral[e] / d.norm()) * (d * d.transpose());
    }
  }
  T /= area;
  const Vec3 &e1 = g.e1[t], &e2 = g.e2[t];
  return {e1.dot(T * e1), 0.5 * (e1.dot(T * e2) + e2.dot(T * e1)), e2.dot(T * e2)};
}

TEST(CurvatureTensor, BallInSpatialOrderIsTheBallOfTheDefinition) {
  // computeCurvatureTensor walks the ball on a copy of the mesh renumbered along a Z-order curve
  // when that is more local than the file's order (a scattered file order made skull's ball 2×
  // slower). The sets must be the definition's; only the order of the sums may differ, so the
  // tensors agree to rounding: each entry is a sum of at most #F terms of size ≤ max|T|, so
  // 1e-12 · max|k| (#F ≈ 1,300 here: a few hundred ulps) is far above rounding and far below any
  // difference of one face in or out of a ball (≥ 1/#ball ≈ 1 %). The mesh: a noisy sphere
  // (radial noise ±2 % of R, so the tensor differs from face to face) whose faces are shuffled,
  // so the Z-order is taken, at two radii (a few rings, and a third of the sphere).
  Mesh clean = test::icosphere(1, 3);
  std::vector<Vec3> points;
  std::uint64_t s = 7;
  auto next = [&s] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  for (auto v : clean.vertices()) points.push_back(vertexPosition(clean, v) * (1 + 0.04 * (next() - 0.5)));
  std::vector<std::array<int, 3>> faces;
  for (auto f : clean.faces()) {
    std::array<int, 3> fv;
    int k = 0;
    for (auto v : clean.fv_range(f)) fv[k++] = v.idx();
    faces.push_back(fv);
  }
  for (std::size_t i = faces.size() - 1; i > 0; --i) std::swap(faces[i], faces[static_cast<std::size_t>(next() * (i + 1))]);
  Mesh mesh = test::makeMesh(points, faces);
  GeometryOptions noTensor;
  noTensor.curvature_tensor = false;
  GeometryResult g = computeGeometry(mesh, noTensor);
  ASSERT_TRUE(g.status.ok()) << g.status.message;
  for (double radius : {0.25, 0.9}) {
    CurvatureTensorOptions o;
    o.radius = radius;
    o.interpolate = false;  // every face's own ball (the seeded interpolation is tested below)
    CurvatureTensorResult r = computeCurvatureTensor(mesh, g.geometry, o);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    double kScale = 0, worst = 0;
    for (const auto& pc : r.curvature) kScale = std::max({kScale, std::abs(pc.kmin), std::abs(pc.kmax)});
    for (int t = 0; t < static_cast<int>(mesh.n_faces()); ++t) {
      const auto ref = referenceBallTensor(mesh, g.geometry, t, radius);
      // Rebuild S = kmin dmax dmaxᵀ + kmax dmin dminᵀ (eigenvector of kmin is dmax, see the header).
      const auto& pc = r.curvature[t];
      const Mat2 S = pc.kmin * pc.dmax * pc.dmax.transpose() + pc.kmax * pc.dmin * pc.dmin.transpose();
      worst = std::max({worst, std::abs(S(0, 0) - ref[0]), std::abs(S(0, 1) - ref[1]), std::abs(S(1, 1) - ref[2])});
    }
    std::printf("[ball r = %.2f] max |k| %.3f, largest tensor difference to the definition %.2e\n", radius, kScale, worst);
    EXPECT_LT(worst, 1e-12 * kScale) << "radius " << radius;
  }
}

// Torus (R = 1 around z, tube radius a = 0.4), nU × nV vertices, each quad split along a diagonal;
// vertices moved along the tube's normal by `noise` · a · (uniform in [−½, ½]).
Mesh torus(int nU, int nV, double noise) {
  const double R = 1, a = 0.4;
  std::vector<Vec3> points;
  std::uint64_t s = 11;
  auto next = [&s] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  for (int i = 0; i < nU; ++i)
    for (int j = 0; j < nV; ++j) {
      const double u = 2 * kPi * i / nU, v = 2 * kPi * j / nV, rho = a * (1 + noise * (next() - 0.5));
      points.emplace_back((R + rho * std::cos(v)) * std::cos(u), (R + rho * std::cos(v)) * std::sin(u), rho * std::sin(v));
    }
  std::vector<std::array<int, 3>> faces;
  auto id = [&](int i, int j) { return ((i + nU) % nU) * nV + (j + nV) % nV; };
  for (int i = 0; i < nU; ++i)
    for (int j = 0; j < nV; ++j) {
      faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return test::makeMesh(points, faces);
}

TEST(CurvatureTensor, SeededInterpolationIsAsAccurateAsEveryFacesBall) {
  // A ball many edges wide is evaluated at seed faces a quarter radius apart and interpolated
  // (curvature_tensor.h). Against the torus's exact principal curvatures (1/a around the tube,
  // cos v / (R + a cos v) around the axis), the interpolated tensor must be as accurate as the
  // balls it interpolates: its mean and 95th-percentile errors within 10 % of theirs plus 1 % of
  // 1/a. The estimator's own error here is its O(r) bias (clean torus) and its noise ~σ_β h/r
  // (vertices moved by ±1 % of a, ~15 % of an edge); the interpolation smooths at the seeds' spacing, below r, so it
  // adds a second-order bias (the linear fit) and removes part of the noise. Radius 0.25 on a
  // 240 × 96 grid: edges ≈ 0.026, r ≈ 9.5 edges, ~720 faces per ball.
  for (double noise : {0.0, 0.02}) {
    SCOPED_TRACE(noise);
    Mesh mesh = torus(240, 96, noise);
    GeometryOptions noTensor;
    noTensor.curvature_tensor = false;
    GeometryResult g = computeGeometry(mesh, noTensor);
    ASSERT_TRUE(g.status.ok()) << g.status.message;
    CurvatureTensorOptions exactOptions, seededOptions;
    exactOptions.radius = seededOptions.radius = 0.25;
    exactOptions.interpolate = false;
    const CurvatureTensorResult exact = computeCurvatureTensor(mesh, g.geometry, exactOptions);
    const CurvatureTensorResult seeded = computeCurvatureTensor(mesh, g.geometry, seededOptions);
    ASSERT_TRUE(exact.status.ok() && seeded.status.ok());
    std::vector<double> exactError, seededError;
    int identical = 0;
    for (auto f : mesh.faces()) {
      const int t = f.idx();
      const Vec3 c = g.geometry.centroid[t];
      const double rxy = std::hypot(c.x(), c.y());
      const double v = std::atan2(c.z(), rxy - 1);
      const double kAxis = std::cos(v) / (1 + 0.4 * std::cos(v)), kTube = 1 / 0.4;
      const double kmin = std::min(kAxis, kTube), kmax = std::max(kAxis, kTube);
      const auto& e = exact.curvature[t];
      const auto& s = seeded.curvature[t];
      exactError.push_back(std::max(std::abs(e.kmin - kmin), std::abs(e.kmax - kmax)));
      seededError.push_back(std::max(std::abs(s.kmin - kmin), std::abs(s.kmax - kmax)));
      identical += s.kmin == e.kmin && s.kmax == e.kmax;
    }
    auto mean = [](const std::vector<double>& x) { return std::accumulate(x.begin(), x.end(), 0.0) / x.size(); };
    auto p95 = [](std::vector<double> x) {
      std::sort(x.begin(), x.end());
      return x[x.size() * 95 / 100];
    };
    std::printf("[seeded, noise %.2f] error to the exact curvature: every face's ball mean %.4f p95 %.4f, "
                "seeded mean %.4f p95 %.4f (1/a = 2.5)\n",
                noise, mean(exactError), p95(exactError), mean(seededError), p95(seededError));
    EXPECT_LT(identical, static_cast<int>(mesh.n_faces()) / 2) << "the seeded path did not run";
    EXPECT_LE(mean(seededError), 1.1 * mean(exactError) + 0.025);
    EXPECT_LE(p95(seededError), 1.1 * p95(exactError) + 0.025);
  }
}

TEST(CurvatureTensor, DefaultRadiusIsTheDesigns) {
  EXPECT_EQ(GeometryOptions{}.curvature_radius_rel, AutoConstraints{}.curvature_radius_rel);
}

}  // namespace
}  // namespace mf
