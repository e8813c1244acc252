// computeGeometry: frames, hinge angles, Gauss–Bonnet and holonomy, over every test mesh and over
// meshes built in code. Tolerances are rounding bounds: a wrong convention or formula is off by an
// angle of order one (or a whole face angle), far above them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "core/common/timer.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "geometry_checks.h"
#include "mesh_builders.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::MeshSet;

Vec3 P(const Mesh& m, Mesh::VertexHandle v) {
  const auto& p = m.point(v);
  return {p[0], p[1], p[2]};
}

// Every property of this file on one mesh, so the big meshes are loaded and processed once.
void checkGeometryInvariants(const Mesh& mesh, const Geometry& g) {
  const std::size_t nF = mesh.n_faces(), nE = mesh.n_edges(), nV = mesh.n_vertices();
  ASSERT_EQ(g.area.size(), nF);
  ASSERT_EQ(g.thetaBar.size(), nE);
  ASSERT_EQ(g.angleDefect.size(), nV);
  ASSERT_EQ(g.curveKappa.size(), mesh.n_halfedges());
  ASSERT_EQ(g.curvature.size(), nF);
  const double eps = std::numeric_limits<double>::epsilon();

  // Frames: orthonormal, right-handed with the normal, e1 along the first halfedge, and cornerUV
  // reproducing the face's edge vectors. Rounding: a few ulps per product, so 1e-12 relative.
  int badFrames = 0, badUV = 0;
  for (auto f : mesh.faces()) {
    const int t = f.idx();
    const Vec3 &n = g.normal[t], &e1 = g.e1[t], &e2 = g.e2[t];
    auto h = mesh.halfedge_handle(f);
    const Vec3 p0 = P(mesh, mesh.from_vertex_handle(h)), p1 = P(mesh, mesh.to_vertex_handle(h));
    const Vec3 p2 = P(mesh, mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    bool ok = std::abs(n.norm() - 1) < 1e-12 && std::abs(e1.norm() - 1) < 1e-12 && std::abs(e2.norm() - 1) < 1e-12 &&
              std::abs(e1.dot(e2)) < 1e-12 && std::abs(n.dot(e1)) < 1e-10 && (n.cross(e1) - e2).norm() < 1e-12 &&
              (p1 - p0).normalized().dot(e1) > 1 - 1e-12 && (p1 - p0).cross(p2 - p0).dot(n) > 0;
    badFrames += !ok;
    const double scale = (p1 - p0).norm() + (p2 - p0).norm();
    const auto& uv = g.cornerUV[t];
    const Vec3 q1 = p0 + uv[1].x() * e1 + uv[1].y() * e2, q2 = p0 + uv[2].x() * e1 + uv[2].y() * e2;
    badUV += !(uv[0].norm() == 0 && std::abs(uv[1].y()) == 0 && (q1 - p1).norm() < 1e-10 * scale &&
               (q2 - p2).norm() < 1e-10 * scale &&
               std::abs(0.5 * (uv[1].x() * uv[2].y()) - g.area[t]) < 1e-10 * g.area[t]);
  }
  EXPECT_EQ(badFrames, 0) << "faces whose frame B̄_t breaks the convention";
  EXPECT_EQ(badUV, 0) << "faces whose cornerUV do not reproduce the triangle";

  // Per edge: transport f0→f1→f0 is the identity, and the shared edge vector has the same
  // coordinates in B̄_f1 as the rotation by thetaBar of its B̄_f0 coordinates (1e-12 relative:
  // two dot products and a 2x2 rotation, each a few ulps).
  int badRoundTrip = 0, badEdgeVector = 0, badDihedral = 0;
  for (auto e : mesh.edges()) {
    const int i = e.idx();
    if (mesh.is_boundary(e)) {
      EXPECT_TRUE(g.boundary[i]);
      EXPECT_EQ(g.thetaBar[i], 0);
      int f = std::max(mesh.face_handle(mesh.halfedge_handle(e, 0)).idx(),
                       mesh.face_handle(mesh.halfedge_handle(e, 1)).idx());
      EXPECT_TRUE(std::isnan(transportAngle(mesh, g.thetaBar, i, f))) << "boundary edge has no transport";
      continue;
    }
    auto h0 = mesh.halfedge_handle(e, 0);
    const int f0 = mesh.face_handle(h0).idx(), f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
    const double there = transportAngle(mesh, g.thetaBar, i, f0), back = transportAngle(mesh, g.thetaBar, i, f1);
    badRoundTrip += !(std::abs(there + back) <= 1e-12);
    const Vec3 d = P(mesh, mesh.to_vertex_handle(h0)) - P(mesh, mesh.from_vertex_handle(h0));
    const Vec2 c0(d.dot(g.e1[f0]), d.dot(g.e2[f0])), c1(d.dot(g.e1[f1]), d.dot(g.e2[f1]));
    badEdgeVector += !((rotation(there) * c0 - c1).norm() <= 1e-12 * d.norm());
    // Dihedral angle: unsigned value agrees with the angle between the normals.
    const double between = std::atan2(g.normal[f0].cross(g.normal[f1]).norm(), g.normal[f0].dot(g.normal[f1]));
    badDihedral += !(std::abs(std::abs(g.dihedral[i]) - between) < 1e-12);
    EXPECT_GT(g.dualLength[i], 0);
  }
  EXPECT_EQ(badRoundTrip, 0) << "edges where transport there and back is not the identity";
  EXPECT_EQ(badEdgeVector, 0) << "edges whose vector does not transport onto itself";
  EXPECT_EQ(badDihedral, 0);

  // Gauss–Bonnet: Σ defects = 2πχ. Each defect is 2π (or π) minus ~valence rounded atan2 values, each
  // within ~4 ulps of π, so the sum is within 16·ε·2π·#V of exact; we allow 1e-12·#V.
  const long chi = static_cast<long>(nV) - static_cast<long>(nE) + static_cast<long>(nF);
  double sum = 0;
  for (double k : g.angleDefect) sum += k;
  EXPECT_NEAR(sum, 2 * kPi * chi, 1e-12 * static_cast<double>(nV)) << "chi = " << chi;
  EXPECT_NEAR(g.angleDefectSum, sum, 1e-9);
  EXPECT_GT(1e-12 * static_cast<double>(nV), 16 * eps * 2 * kPi * static_cast<double>(nV));

  // Hinge holonomy: transporting across the edges of an interior vertex in counter-clockwise order
  // rotates by minus the total angle (see geometry.h), i.e. by the defect modulo 2π. The sum has
  // valence terms of rounding ~1e-15 each: 1e-9 is generous.
  int badHolonomy = 0;
  for (auto v : mesh.vertices()) {
    if (mesh.is_boundary(v)) continue;
    Mesh::HalfedgeHandle h = mesh.halfedge_handle(v);
    const auto start = h;
    double holonomy = 0;
    std::size_t steps = 0;
    do {
      // From face(h) across the edge of prev(h) (which ends at v) into the next face counter-clockwise.
      auto p = mesh.prev_halfedge_handle(h);
      holonomy += transportAngle(mesh, g.thetaBar, mesh.edge_handle(p).idx(), mesh.face_handle(h).idx());
      h = mesh.opposite_halfedge_handle(p);
    } while (h != start && ++steps < 10000);
    badHolonomy += !(std::abs(wrapAngle(holonomy - g.angleDefect[v.idx()])) < 1e-9);
  }
  EXPECT_EQ(badHolonomy, 0) << "interior vertices whose holonomy is not their angle defect";

  // Stats.
  double area = 0, length = 0;
  for (double a : g.area) area += a;
  for (double l : g.length) length += l;
  EXPECT_NEAR(g.totalArea, area, 1e-12 * area);
  EXPECT_NEAR(g.meanEdgeLength, length / nE, 1e-12 * length / nE);
}

TEST(Geometry, InvariantsOverAllMeshes) {
  auto paths = test::testMeshes(MeshSet::All);
  ASSERT_FALSE(paths.empty());
  for (const auto& path : paths) {
    SCOPED_TRACE(path);
    LoadMeshResult loaded = loadMeshFromFile(path);
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    Timer timer;
    GeometryOptions oneRing;
    oneRing.curvature_radius_rel = 0;  // the invariants hold for any neighbourhood; the ball costs igea 3 s
    GeometryResult r = computeGeometry(loaded.mesh, oneRing);
    const double seconds = timer.seconds();
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    std::printf("[geometry] %s: %zu faces, %.3f s, %zu curves\n", path.c_str(), loaded.mesh.n_faces(), seconds,
                r.geometry.curves.size());
    checkGeometryInvariants(loaded.mesh, r.geometry);
    test::checkCurveStructure(loaded.mesh, r.geometry);

    // Consistent with the mesh layer's report.
    const MeshReport& rep = loaded.report;
    const Geometry& g = r.geometry;
    EXPECT_EQ(rep.faces, loaded.mesh.n_faces());
    EXPECT_EQ(rep.vertices, loaded.mesh.n_vertices());
    EXPECT_EQ(rep.edges, loaded.mesh.n_edges());
    EXPECT_NEAR(g.angleDefectSum, 2 * kPi * rep.euler_characteristic, 1e-12 * rep.vertices);
    EXPECT_NEAR(g.bboxDiagonal, rep.bbox_diagonal, 1e-9 * rep.bbox_diagonal);
    // Boundary curves chain (end vertex → the curve starting there) into the report's loops.
    std::map<int, int> curveStartingAt;
    std::size_t boundaryEdges = 0, curveBoundaryEdges = 0;
    for (bool b : g.boundary) boundaryEdges += b;
    for (std::size_t c = 0; c < g.curves.size(); ++c) {
      if (!g.curves[c].boundary) continue;
      curveBoundaryEdges += g.curves[c].halfedges.size();
      auto h = loaded.mesh.halfedge_handle(g.curves[c].halfedges.front());
      EXPECT_TRUE(curveStartingAt.emplace(loaded.mesh.from_vertex_handle(h).idx(), static_cast<int>(c)).second)
          << "two boundary curves start at one vertex";
    }
    EXPECT_EQ(curveBoundaryEdges, boundaryEdges);
    std::set<int> seen;
    std::size_t loops = 0;
    for (auto& [v, c0] : curveStartingAt) {
      if (seen.count(c0)) continue;
      ++loops;
      int c = c0;
      for (std::size_t guard = 0; guard <= g.curves.size() && !seen.count(c); ++guard) {
        seen.insert(c);
        auto last = loaded.mesh.halfedge_handle(g.curves[c].halfedges.back());
        auto it = curveStartingAt.find(loaded.mesh.to_vertex_handle(last).idx());
        ASSERT_NE(it, curveStartingAt.end()) << "a boundary curve ends where no boundary curve starts";
        c = it->second;
      }
    }
    EXPECT_EQ(loops, rep.boundary_loops);
  }
}

TEST(Geometry, InvariantsOnBuiltMeshes) {
  for (const Mesh& mesh : {test::icosphere(1.5, 2), test::cylinder(1, 2, 24, 12), test::planarGrid(2, 1, 12, 7, 0.3),
                           test::flatDisk(1, 6, 48)}) {
    GeometryResult r = computeGeometry(mesh);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    checkGeometryInvariants(mesh, r.geometry);
    test::checkCurveStructure(mesh, r.geometry);
  }
}

TEST(Geometry, FlatMeshHasNoCurvatureAndZeroDefects) {
  // A jittered planar grid: interior defects 0, hinge angles are exact frame rotations, the
  // dihedral angles vanish, and the boundary defects are the polygon's exterior angles
  // (π/2 at the 4 corners, 0 elsewhere). Rounding only: 1e-12.
  Mesh mesh = test::planarGrid(3, 2, 9, 6, 0.3);
  GeometryResult r = computeGeometry(mesh);
  ASSERT_TRUE(r.status.ok());
  const Geometry& g = r.geometry;
  int corners = 0;
  for (auto v : mesh.vertices()) {
    const double k = g.angleDefect[v.idx()];
    if (std::abs(k - kPi / 2) < 1e-12) ++corners;
    else EXPECT_NEAR(k, 0, 1e-12);
  }
  EXPECT_EQ(corners, 4);
  for (auto e : mesh.edges()) EXPECT_NEAR(g.dihedral[e.idx()], 0, 1e-12);
  for (const auto& pc : g.curvature) {
    EXPECT_NEAR(pc.kmin, 0, 1e-12);
    EXPECT_NEAR(pc.kmax, 0, 1e-12);
  }
  // In the plane z = 0 with upward normals, thetaBar is the difference of the e1 angles.
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const int f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)).idx();
    const int f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
    const double a0 = std::atan2(g.e1[f0].y(), g.e1[f0].x()), a1 = std::atan2(g.e1[f1].y(), g.e1[f1].x());
    EXPECT_NEAR(wrapAngle(g.thetaBar[e.idx()] - (a0 - a1)), 0, 1e-12);
  }
}

TEST(Geometry, WithoutTheCurvatureTensorEverythingElseIsTheSame) {
  // curvature_tensor = false skips one independent step: the curvature is empty and every other
  // field is bitwise the one computed with it.
  Mesh mesh = test::cylinder(1, 2, 24, 12);   // with boundary curves, so curveKappa is not all NaN
  GeometryOptions without;
  without.curvature_tensor = false;
  GeometryResult a = computeGeometry(mesh), b = computeGeometry(mesh, without);
  ASSERT_TRUE(a.status.ok() && b.status.ok());
  EXPECT_EQ(a.geometry.curvature.size(), mesh.n_faces());
  EXPECT_TRUE(b.geometry.curvature.empty());
  EXPECT_EQ(a.geometry.area, b.geometry.area);
  EXPECT_EQ(a.geometry.thetaBar, b.geometry.thetaBar);
  EXPECT_EQ(a.geometry.angleDefect, b.geometry.angleDefect);
  EXPECT_EQ(a.geometry.feature, b.geometry.feature);
  ASSERT_EQ(a.geometry.curveKappa.size(), b.geometry.curveKappa.size());
  for (std::size_t h = 0; h < a.geometry.curveKappa.size(); ++h) {  // NaN off the curves, on both
    const double ka = a.geometry.curveKappa[h], kb = b.geometry.curveKappa[h];
    EXPECT_TRUE(ka == kb || (std::isnan(ka) && std::isnan(kb))) << "halfedge " << h;
  }
}

TEST(Geometry, ConvexSurfaceHasPositiveDihedralAngles) {
  // Outward normals on a convex polyhedron: every dihedral angle is > 0 (the sign convention),
  // and each equals the angle between the normals.
  Mesh mesh = test::icosphere(1, 2);
  GeometryResult r = computeGeometry(mesh);
  ASSERT_TRUE(r.status.ok());
  for (auto e : mesh.edges()) EXPECT_GT(r.geometry.dihedral[e.idx()], 0);
  for (double k : r.geometry.angleDefect) EXPECT_GT(k, 0);
}

TEST(Geometry, RefusesBadInput) {
  Mesh empty;
  GeometryResult r = computeGeometry(empty);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("no faces"), std::string::npos);

  // A zero-area face (collinear vertices) is named.
  Mesh flat = test::makeMesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}});
  r = computeGeometry(flat);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("face 0"), std::string::npos);

  Mesh nanMesh = test::makeMesh({{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}}, {{0, 1, 2}});
  r = computeGeometry(nanMesh);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("vertex 2"), std::string::npos);

  GeometryOptions bad;
  bad.feature_angle_deg = std::nan("");
  r = computeGeometry(test::icosphere(1, 0), bad);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
}

TEST(Geometry, TransportAngleOfNonAdjacentFaceIsNaN) {
  Mesh mesh = test::icosphere(1, 1);
  GeometryResult r = computeGeometry(mesh);
  ASSERT_TRUE(r.status.ok());
  auto e = mesh.edge_handle(0);
  const int f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)).idx();
  const int f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
  int other = 0;
  while (other == f0 || other == f1) ++other;
  EXPECT_TRUE(std::isnan(transportAngle(mesh, r.geometry.thetaBar, 0, other)));
  EXPECT_TRUE(std::isnan(transportAngle(mesh, r.geometry.thetaBar, -1, f0)));
  EXPECT_EQ(transportAngle(mesh, r.geometry.thetaBar, 0, f0), r.geometry.thetaBar[0]);
}

}  // namespace
}  // namespace mf

namespace mf {
namespace {

TEST(Geometry, IsolatedVertexKeepsGaussBonnet) {
  // A triangle (a disk, χ = 1) plus an isolated point (χ = 1): defects π−angle at the three corners
  // sum to 2π, the point counts 2π, total 4π = 2π·χ.
  Mesh mesh = test::makeMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}}, {{0, 1, 2}});
  GeometryResult r = computeGeometry(mesh);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_NEAR(r.geometry.angleDefectSum, 4 * kPi, 1e-12);
  EXPECT_FALSE(r.geometry.boundaryVertex[3]);
}

}  // namespace
}  // namespace mf
