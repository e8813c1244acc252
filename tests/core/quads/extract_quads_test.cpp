// Quad extraction from locally bad integer-grid maps: regions where the map folds are cut out and
// closed by valid quad patches (repair_quad_holes.h), and reported. The output is checked by an
// independent checker (checkQuadMesh below), not by measureQuadQuality.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "core/field/connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/quads/extract_quads.h"
#include "core/mesh/mesh_topology.h"
#include "core/quads/quadrangulate.h"
#include "core/quads/surface_topology.h"
#include "map_perturbation.h"
#include "quad_test_fields.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::planarMap;

// Closest point on triangle abc (by projecting to the plane and clamping to the edges: exact, if
// slow; the meshes here are small).
Vec3 closest(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 n = (b - a).cross(c - a).normalized();
  Vec3 q = p - n * n.dot(p - a);
  auto inside = [&](const Vec3& x, const Vec3& y) { return (y - x).cross(q - x).dot(n) >= 0; };
  if (inside(a, b) && inside(b, c) && inside(c, a)) return q;
  auto seg = [&](const Vec3& x, const Vec3& y) {
    double t = std::clamp((p - x).dot(y - x) / (y - x).squaredNorm(), 0.0, 1.0);
    return Vec3(x + t * (y - x));
  };
  Vec3 best = seg(a, b);
  for (Vec3 s : {seg(b, c), seg(c, a)})
    if ((s - p).norm() < (best - p).norm()) best = s;
  return best;
}

struct Check {
  bool manifold = true;      // every edge in ≤ 2 quads, opposite directions, one fan per vertex
  bool closed = true;        // every edge in exactly 2 quads
  bool distinct = true;      // no quad repeats a vertex
  std::size_t boundaryEdges = 0;
  double minScaledJacobian = 1e300;  // signed by the normal of the input face closest to the corner
  double maxDistance = 0;            // of any vertex from the input surface
};

// The independent checker the brief asks for.
Check checkQuadMesh(const Mesh& mesh, const QuadMesh& q) {
  Check c;
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : q.quads) {
    for (int k = 0; k < 4; ++k) {
      ++directed[{f[k], f[(k + 1) % 4]}];
      for (int l = k + 1; l < 4; ++l) c.distinct &= f[k] != f[l];
    }
  }
  for (const auto& [e, n] : directed) {
    if (n > 1) c.manifold = false;
    if (!directed.count({e.second, e.first})) ++c.boundaryEdges, c.closed = false;
  }
  // One fan per vertex: corners at v joined when they share an edge at v.
  std::map<int, std::vector<std::pair<int, int>>> corners;  // v → (prev, next) per corner
  for (const auto& f : q.quads)
    for (int k = 0; k < 4; ++k) corners[f[k]].push_back({f[(k + 3) % 4], f[(k + 1) % 4]});
  for (auto& [v, cs] : corners) {
    std::vector<int> comp(cs.size());
    for (std::size_t i = 0; i < cs.size(); ++i) comp[i] = static_cast<int>(i);
    bool changed = true;
    while (changed) {
      changed = false;
      for (std::size_t i = 0; i < cs.size(); ++i)
        for (std::size_t j = 0; j < cs.size(); ++j)
          if (cs[i].second == cs[j].first && comp[j] != comp[i]) {
            int m = std::min(comp[i], comp[j]);
            changed |= comp[i] != m || comp[j] != m;
            comp[i] = comp[j] = m;
          }
    }
    if (std::set<int>(comp.begin(), comp.end()).size() > 1) c.manifold = false;
  }
  auto nearest = [&](const Vec3& p, Vec3* normal) {
    double best = 1e300;
    for (auto fh : mesh.faces()) {
      auto h = mesh.halfedge_handle(fh);
      Vec3 a = vertexPosition(mesh, mesh.from_vertex_handle(h)), b = vertexPosition(mesh, mesh.to_vertex_handle(h)),
           cc = vertexPosition(mesh, mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
      double d = (closest(p, a, b, cc) - p).norm();
      if (d < best) best = d, *normal = (b - a).cross(cc - a).normalized();
    }
    return best;
  };
  // Scaled Jacobian as in the issue: the quad's normal (from its diagonals) turned to agree with the
  // input surface, taken as the normals of the input faces nearest to its four vertices.
  for (const auto& f : q.quads) {
    Vec3 surface = Vec3::Zero();
    for (int v : f) {
      Vec3 n;
      nearest(q.positions[v], &n);
      surface += n;
    }
    Vec3 n = (q.positions[f[2]] - q.positions[f[0]]).cross(q.positions[f[3]] - q.positions[f[1]]);
    n = n.norm() > 0 ? Vec3(n.normalized()) : surface;
    if (n.dot(surface) < 0) n = -n;
    for (int k = 0; k < 4; ++k) {
      Vec3 p = q.positions[f[k]], a = q.positions[f[(k + 1) % 4]] - p, b = q.positions[f[(k + 3) % 4]] - p;
      c.minScaledJacobian = std::min(c.minScaledJacobian, a.cross(b).dot(n) / (a.norm() * b.norm()));
    }
  }
  std::set<int> used;
  for (const auto& f : q.quads) used.insert(f.begin(), f.end());
  for (int v : used) {
    Vec3 n;
    c.maxDistance = std::max(c.maxDistance, nearest(q.positions[v], &n));
  }
  return c;
}

// Moves vertex v's uv by `shift` in every face that holds it (all charts agree where no edge is
// cut), folding some of its faces; returns the folded faces.
std::vector<int> foldAt(const Mesh& mesh, SeamlessMap& m, int v, const Vec2& shift) {
  for (auto f : mesh.vf_range(Mesh::VertexHandle(v))) {
    auto c = faceCorners(mesh, f);
    for (int k = 0; k < 3; ++k)
      if (c[k] == v) m.uv[f.idx()][k] += shift;
  }
  std::vector<int> folded;
  for (auto f : mesh.faces()) {
    const auto& u = m.uv[f.idx()];
    Vec2 a = u[1] - u[0], b = u[2] - u[0];
    if (a.x() * b.y() - a.y() * b.x() <= 0) folded.push_back(f.idx());
  }
  return folded;
}

int nearestVertex(const Mesh& mesh, const Vec3& p) {
  int best = 0;
  for (auto v : mesh.vertices())
    if ((vertexPosition(mesh, v) - p).norm() < (vertexPosition(mesh, Mesh::VertexHandle(best)) - p).norm()) best = v.idx();
  return best;
}

// Every reported region names valid input faces, a reason and its patch; the folded faces are in
// some region (they cannot be in the output's grid part).
void expectRegionsCover(const Mesh& mesh, const QuadExtractionResult& r, const std::vector<int>& folded) {
  ASSERT_FALSE(r.repairs.empty());
  std::set<int> named;
  for (const auto& p : r.repairs) {
    EXPECT_EQ(p.kind, "repaired_region");
    EXPECT_GT(p.quadsFilled, 0u);
    EXPECT_FALSE(p.faces.empty());
    EXPECT_NE(p.message.find("fold_over"), std::string::npos) << p.message;
    for (int f : p.faces) EXPECT_TRUE(f >= 0 && f < static_cast<int>(mesh.n_faces()));
    named.insert(p.faces.begin(), p.faces.end());
  }
  // Regions list up to 20 faces; a fold of a few faces is named in full.
  if (folded.size() <= 4)
    for (int f : folded) EXPECT_TRUE(named.count(f) || r.repairs.front().count > 20) << "folded face " << f << " not named";
}

TEST(ExtractQuads, CleanPlanarMapGivesExactlyTheGridAndNoRepair) {
  Mesh mesh = test::flatGrid(10, 3.0);
  auto geo = computeGeometry(mesh);
  ASSERT_TRUE(geo.status.ok());
  auto r = extractQuads(mesh, geo.geometry, planarMap(mesh, 0.3));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.problems.empty());
  EXPECT_TRUE(r.repairs.empty());
  EXPECT_TRUE(r.mapProblems.empty());
  EXPECT_EQ(r.quads.quads.size(), 100u);  // (3 / 0.3)²
  Check c = checkQuadMesh(mesh, r.quads);
  EXPECT_TRUE(c.manifold && c.distinct);
  EXPECT_EQ(c.boundaryEdges, 40u);
  EXPECT_GT(c.minScaledJacobian, 1 - 1e-9);  // squares
  EXPECT_LT(c.maxDistance, 1e-12);
}

TEST(ExtractQuads, FoldedPatchInAFlatGridIsRepairedAndReported) {
  Mesh mesh = test::flatGrid(12, 3.0);
  auto geo = computeGeometry(mesh);
  ASSERT_TRUE(geo.status.ok());
  SeamlessMap map = planarMap(mesh, 0.3);
  // Vertex spacing 0.25 = 0.83 grid units: a shift of 1.3 units carries the vertex over its
  // neighbours, folding faces on one side.
  std::vector<int> folded = foldAt(mesh, map, nearestVertex(mesh, Vec3(1.5, 1.5, 0)), Vec2(1.3, 0.6));
  ASSERT_FALSE(folded.empty());
  ExtractQuadsOptions raw;
  raw.repair = false;
  auto before = extractQuads(mesh, geo.geometry, map, raw);
  ASSERT_TRUE(before.status.ok());
  EXPECT_FALSE(before.problems.empty());  // the fold breaks the plain extraction
  auto r = extractQuads(mesh, geo.geometry, map);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  for (const auto& p : r.problems) ADD_FAILURE() << p.kind << ": " << p.message;
  expectRegionsCover(mesh, r, folded);
  Check c = checkQuadMesh(mesh, r.quads);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.distinct);
  EXPECT_EQ(c.boundaryEdges, 40u);  // the fold is inside: the square's outline is untouched
  EXPECT_GT(c.minScaledJacobian, 0.0);
  EXPECT_LT(c.maxDistance, 1e-12);  // patch vertices on the plane
  // Everything outside the region is the grid: at least the 100 grid squares minus those cut out.
  std::size_t removed = 0, filled = 0;
  for (const auto& p : r.repairs) removed += p.quadsRemoved, filled += p.quadsFilled;
  EXPECT_EQ(r.quads.quads.size(), 100u - removed + filled);
}

TEST(ExtractQuads, FoldAtTheBoundaryKeepsTheBoundaryOnQuadEdges) {
  Mesh mesh = test::flatGrid(12, 3.0);
  auto geo = computeGeometry(mesh);
  ASSERT_TRUE(geo.status.ok());
  SeamlessMap map = planarMap(mesh, 0.3);
  // The vertex next to the boundary at x = 0, pushed towards it and along it.
  std::vector<int> folded = foldAt(mesh, map, nearestVertex(mesh, Vec3(0.25, 1.5, 0)), Vec2(-1.2, 0.7));
  ASSERT_FALSE(folded.empty());
  auto r = extractQuads(mesh, geo.geometry, map);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  for (const auto& p : r.problems) ADD_FAILURE() << p.kind << ": " << p.message;
  expectRegionsCover(mesh, r, folded);
  Check c = checkQuadMesh(mesh, r.quads);
  EXPECT_TRUE(c.manifold);
  EXPECT_GT(c.minScaledJacobian, 0.0);
  EXPECT_LT(c.maxDistance, 1e-12);
  // Boundary edges of the output lie on the square's outline, which has its 4 corners as vertices.
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : r.quads.quads)
    for (int k = 0; k < 4; ++k) ++directed[{f[k], f[(k + 1) % 4]}];
  auto onOutline = [](const Vec3& p) {
    return std::min({std::abs(p.x()), std::abs(p.x() - 3), std::abs(p.y()), std::abs(p.y() - 3)}) < 1e-9;
  };
  std::size_t boundary = 0;
  for (const auto& [e, n] : directed)
    if (!directed.count({e.second, e.first})) {
      ++boundary;
      const Vec3 &a = r.quads.positions[e.first], &b = r.quads.positions[e.second];
      EXPECT_TRUE(onOutline(a) && onOutline(b) && onOutline(0.5 * (a + b))) << a.transpose() << " – " << b.transpose();
    }
  EXPECT_GE(boundary, 38u);  // about 40 edges of length 0.3 on a perimeter of 12
  for (Vec3 corner : {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(3, 3, 0), Vec3(0, 3, 0)}) {
    bool found = false;
    for (const auto& p : r.quads.positions) found |= (p - corner).norm() < 1e-9;
    EXPECT_TRUE(found) << "corner " << corner.transpose();
  }
}

TEST(ExtractQuads, FoldedPatchOnTheCubeGivesAClosedValidMesh) {
  auto loaded = loadMeshFromFile(test::examplesDir() + "/cube.obj");
  ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
  const Mesh& mesh = loaded.mesh;
  auto geo = computeGeometry(mesh);
  ASSERT_TRUE(geo.status.ok());
  ParameterizeOptions opt;
  opt.quad_size = 2.0 / 8;  // 8 × 8 quads per side
  auto clean = quadrangulate(mesh, geo.geometry, test::axisAlignedField(mesh, geo.geometry), opt);
  ASSERT_TRUE(clean.status.ok()) << clean.status.message;
  ASSERT_TRUE(clean.problems.empty() && clean.repairs.empty());
  ASSERT_EQ(clean.quads.quads.size(), 384u);
  // A vertex none of whose edges is cut: its corners share one chart.
  SeamlessMap map = clean.map;
  int v = -1;
  for (auto vh : mesh.vertices()) {
    bool free = !mesh.is_boundary(vh);
    for (auto e : mesh.ve_range(vh)) free &= !map.cut[e.idx()] && map.rotation[e.idx()] == 0 && map.translation[e.idx()].isZero();
    // a side's centre (normal along one axis at every face around it)
    Vec3 p = vertexPosition(mesh, vh);
    int far = 0;
    for (int k = 0; k < 3; ++k) far += std::abs(std::abs(p[k]) - 1) < 1e-9;
    if (free && far == 1) { v = vh.idx(); break; }
  }
  ASSERT_GE(v, 0) << "no side centre off the cut";
  // Vertex spacing 1 = 4 grid units; a shift of 4.5 units folds faces around it.
  std::vector<int> folded = foldAt(mesh, map, v, Vec2(4.5, 1.0));
  ASSERT_FALSE(folded.empty());
  auto r = extractQuads(mesh, geo.geometry, map);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  for (const auto& p : r.problems) ADD_FAILURE() << p.kind << ": " << p.message;
  expectRegionsCover(mesh, r, folded);
  Check c = checkQuadMesh(mesh, r.quads);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.distinct);
  EXPECT_GT(c.minScaledJacobian, 0.0);
  EXPECT_LT(c.maxDistance, 1e-9);
}

// A map folded over most of a square (every interior vertex right of x = 0.6 thrown about by up to 10
// grid cells, 5 vertex spacings): the hole's loop is too long to fill, and the few grid quads left
// lie in a strip. The output must still cover the square — the component remeshed — never 18 quads
// beside one hole that swallowed the rest (the old rule counted only the faces along the hole's loop,
// under half of the square's). The covered area is exact either way (a planar square, quads with
// their vertices on it), so it is compared to 9 up to rounding.
TEST(ExtractQuads, AMapFoldedOverMostOfTheSurfaceIsRemeshedNotLeftAsAHole) {
  Mesh mesh = test::flatGrid(30, 3.0);
  auto geo = computeGeometry(mesh);
  ASSERT_TRUE(geo.status.ok());
  SeamlessMap map = planarMap(mesh, 0.03);
  unsigned seed = 12345;
  auto next = [&] { seed = seed * 1103515245u + 12345u; return (seed >> 8) % 1000 / 1000.0; };
  std::size_t thrown = 0;
  for (auto v : mesh.vertices()) {
    if (mesh.is_boundary(v) || vertexPosition(mesh, v).x() < 0.6) continue;
    foldAt(mesh, map, v.idx(), Vec2(20 * (next() - 0.5), 20 * (next() - 0.5)));
    ++thrown;
  }
  ASSERT_GT(thrown, 600u);
  auto r = extractQuads(mesh, geo.geometry, map);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  for (const auto& p : r.problems) ADD_FAILURE() << p.kind << ": " << p.message;
  double area = 0;
  for (const auto& f : r.quads.quads) {
    const auto& P = r.quads.positions;
    area += 0.5 * (P[f[2]] - P[f[0]]).cross(P[f[3]] - P[f[1]]).norm();
  }
  EXPECT_NEAR(area, 9.0, 1e-9);
  // Edge-manifold and consistently oriented (checkQuadMesh's distance test is quadratic: too slow for
  // these 5k quads; every vertex is on the plane z = 0 by construction of both outputs).
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : r.quads.quads)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(++directed[std::make_pair(f[k], f[(k + 1) % 4])], 1);
}

// A strip [0, 6] × [0, 0.6] (40 × 4 squares of 0.15, each split in two triangles), z = 0.
Mesh flatStrip() {
  Mesh mesh;
  const int nx = 40, ny = 4;
  std::vector<Mesh::VertexHandle> v;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) v.push_back(mesh.add_vertex(Mesh::Point(0.15 * i, 0.15 * j, 0)));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      auto a = v[j * (nx + 1) + i], b = v[j * (nx + 1) + i + 1], c = v[(j + 1) * (nx + 1) + i + 1],
           d = v[(j + 1) * (nx + 1) + i];
      if ((i + j) % 2) mesh.add_face(a, b, c), mesh.add_face(a, c, d);
      else mesh.add_face(a, b, d), mesh.add_face(b, c, d);
    }
  return mesh;
}

// A fold across a strip two grid cells wide (hele_shaw's fingers and necks): the hole it leaves
// runs from one side of the boundary to the other and cuts the grid in two parts. Both touch the
// boundary, so the hole between them is a disk whose loop runs along the boundary; the smaller part
// is grid, not an island to remove. The old rule removed every part but the largest (hele_shaw:
// holes grew over 96 % of the area and the whole disk was split triangle by triangle).
TEST(ExtractQuads, AFoldAcrossANarrowStripKeepsTheGridOnBothSides) {
  Mesh mesh = flatStrip();
  auto geo = computeGeometry(mesh);
  ASSERT_TRUE(geo.status.ok());
  SeamlessMap map = planarMap(mesh, 0.3);  // 20 × 2 grid squares
  std::vector<int> folded = foldAt(mesh, map, nearestVertex(mesh, Vec3(1.95, 0.3, 0)), Vec2(1.3, 0.6));
  ASSERT_FALSE(folded.empty());
  auto r = extractQuads(mesh, geo.geometry, map);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  for (const auto& p : r.problems) ADD_FAILURE() << p.kind << ": " << p.message;
  expectRegionsCover(mesh, r, folded);
  {
    // The old rule (keep_boundary_islands = false) loses the left part: this test fails there.
    ExtractQuadsOptions old;
    old.keep_boundary_islands = false;
    auto o = extractQuads(mesh, geo.geometry, map, old);
    ASSERT_TRUE(o.status.ok());
    std::size_t oldFilled = 0;
    for (const auto& p : o.repairs) oldFilled += p.quadsFilled;
    EXPECT_LT(o.quads.quads.size() - oldFilled, 34u);
  }
  std::size_t regionFaces = 0, filled = 0;
  for (const auto& p : r.repairs) regionFaces += p.count, filled += p.quadsFilled;
  // The fold and its one-ring seed growth touch about 3 grid columns (of 20) across the strip; the
  // 6 columns left of it are the smaller part the old rule cut away.
  EXPECT_LT(regionFaces, mesh.n_faces() / 5) << "repair regions cover " << regionFaces << " of " << mesh.n_faces() << " faces";
  // Grid squares left of the fold (x < 1.2) survive as they were.
  std::size_t leftSquares = 0;
  for (const auto& f : r.quads.quads) {
    double maxX = 0;
    for (int v : f) maxX = std::max(maxX, r.quads.positions[v].x());
    if (maxX < 1.2 + 1e-9) ++leftSquares;
  }
  EXPECT_EQ(leftSquares, 8u);  // 4 columns × 2 rows of 0.3
  Check c = checkQuadMesh(mesh, r.quads);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.distinct);
  EXPECT_GT(c.minScaledJacobian, 0.0);
  EXPECT_LT(c.maxDistance, 1e-12);
  // The grid quads kept: all 40 but those of the fold's 3 columns (the old rule: 25).
  ASSERT_GE(r.quads.quads.size(), filled);
  EXPECT_GE(r.quads.quads.size() - filled, 34u);
}

// Real maps: the smoothest boundary- and feature-aligned cross field of the small meshes, whose
// maps still fold in places: the output must be valid everywhere, with the repairs reported.
TEST(ExtractQuads, RealMapsGiveValidMeshes) {
  for (const std::string& path : test::testMeshes(test::MeshSet::Small)) {
    auto loaded = loadMeshFromFile(path);
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    if (loaded.mesh.n_faces() > 600) continue;  // the larger ones run through the CLI / benchmark (runtime)
    SCOPED_TRACE(path);
    auto geo = computeGeometry(loaded.mesh);
    ASSERT_TRUE(geo.status.ok());
    FieldOptions fo;
    fo.symmetry = 4;
    fo.align_boundary = true;
    auto field = solveField(loaded.mesh, geo.geometry, euclideanConnection(geo.geometry), {}, fo);
    ASSERT_TRUE(field.status.ok()) << field.status.message;
    ParameterizeOptions po;
    po.target_quads = 600;  // as quads_test.cpp (the cube is a clean grid there)
    auto r = quadrangulate(loaded.mesh, geo.geometry, field.field, po);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    for (const auto& p : r.problems) ADD_FAILURE() << p.kind << ": " << p.message;
    EXPECT_TRUE(r.quality.pureQuad);
    EXPECT_EQ(r.quality.repairedRegions, r.repairs.size());
    Check c = checkQuadMesh(loaded.mesh, r.quads);
    EXPECT_TRUE(c.manifold);
    EXPECT_TRUE(c.distinct);
    EXPECT_EQ(c.closed, loaded.report.boundary_loops == 0);
    EXPECT_GT(c.minScaledJacobian, 0.0);
    EXPECT_LT(c.maxDistance, 1e-6 * geo.geometry.bboxDiagonal);  // every vertex on the input surface
    std::printf("[extract] %s: %zu quads, %zu repaired regions (%zu quads), min SJ %.3f\n", path.c_str(),
                r.quads.quads.size(), r.repairs.size(), r.quality.repairedQuads, c.minScaledJacobian);
  }
}

// A 3 × 3 square of unit cells without the centre one (an annulus: Euler characteristic 0, two
// boundary loops): the input as triangles, the quads as the cells (all, or without the centre).
struct SquareRing {
  Mesh mesh;
  QuadMesh ring, filled;
};

SquareRing squareRing() {
  SquareRing s;
  std::vector<Mesh::VertexHandle> v;
  for (int j = 0; j <= 3; ++j)
    for (int i = 0; i <= 3; ++i) {
      v.push_back(s.mesh.add_vertex(Mesh::Point(i, j, 0)));
      s.ring.positions.push_back(Vec3(i, j, 0));
    }
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const int a = 4 * j + i, b = a + 1, c = a + 5, d = a + 4;
      s.filled.quads.push_back({a, b, c, d});
      if (i == 1 && j == 1) continue;
      s.mesh.add_face(v[a], v[b], v[c]);
      s.mesh.add_face(v[a], v[c], v[d]);
      s.ring.quads.push_back({a, b, c, d});
    }
  s.filled.positions = s.ring.positions;
  return s;
}

// A repair patch that closes a hole of the input (a disk filled where the input had a hole or a
// handle) is a problem of the output, named with where it happened; quads of the same topology are not.
TEST(ExtractQuads, AClosedHoleOfTheInputIsReported) {
  const SquareRing s = squareRing();
  EXPECT_TRUE(quadTopologyProblems(s.mesh, s.ring, {}).empty());
  QuadProblem patch;
  patch.kind = "repaired_region";
  patch.faces = {3, 4, 5};
  patch.count = 3;
  const std::vector<QuadProblem> problems = quadTopologyProblems(s.mesh, s.filled, {patch});
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].kind, "boundary_loop_lost");
  EXPECT_NE(problems[0].message.find("1 in the quad mesh, 2 in the input"), std::string::npos) << problems[0].message;
  EXPECT_EQ(problems[0].faces, patch.faces);
  EXPECT_EQ(problems[1].kind, "topology_changed");
  EXPECT_NE(problems[1].message.find("1 in the quad mesh, 0 in the input"), std::string::npos) << problems[1].message;
}

// The input's counts (meshTopology, from the mesh's incidences) and the quads' (surfaceTopology, of
// polygons) agree on the same surface: the ring (χ 0, two loops) and the shipped closed meshes (cube
// and spot: spheres, χ 2; bob_small: a torus, χ 0), given as their triangles.
TEST(ExtractQuads, TheInputsAndThePolygonsTopologyCountsAgree) {
  auto triangles = [](const Mesh& m) {
    std::vector<std::array<int, 3>> t;
    for (auto f : m.faces()) {
      std::array<int, 3> c{};
      int k = 0;
      for (auto v : m.fv_range(f)) c[k++] = v.idx();
      t.push_back(c);
    }
    return t;
  };
  std::vector<Mesh> meshes{squareRing().mesh};
  for (const char* name : {"cube.obj", "spot.obj", "bob_small.obj"}) {
    auto loaded = loadMeshFromFile(test::examplesDir() + "/" + name);
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    meshes.push_back(loaded.mesh);
  }
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const MeshTopology a = meshTopology(meshes[i]);
    const SurfaceTopology b = surfaceTopology(triangles(meshes[i]));
    EXPECT_EQ(a.euler_characteristic, b.euler) << i;
    EXPECT_EQ(static_cast<int>(a.boundary_loops), b.boundaryLoops) << i;
    const long euler[] = {0, 2, 2, 0};
    EXPECT_EQ(b.euler, euler[i]) << i;
    EXPECT_EQ(b.boundaryLoops, i == 0 ? 2 : 0) << i;
  }
}

// Extraction depends continuously on the map: moving every vertex's uv by 1e-9 … 1e-7 of a cell (the
// same point in all its charts, map_perturbation.h) leaves the quads as they were, on maps whose
// mesh vertices lie on iso-lines and grid points (the most degenerate integer-grid maps there are):
// the flat grid's vertices all sit on integer points, the cube's edges run along iso-lines across
// its seams and its corners are singular. Before the map was snapped to its integers
// (extract_quads.cpp, snapToIntegers), a 1e-9 move broke traces through the vertices (the flat
// grid: unpaired edges and repairs).
TEST(ExtractQuads, AMapMovedFarBelowACellGivesTheSameQuads) {
  struct Case {
    std::string name;
    Mesh mesh;
    SeamlessMap map;
    std::size_t quads;
  };
  std::vector<Case> cases;
  {
    Mesh grid = test::flatGrid(10, 3.0);
    SeamlessMap m = planarMap(grid, 0.3);
    cases.push_back({"flat grid", std::move(grid), std::move(m), 100});
  }
  {
    auto loaded = loadMeshFromFile(test::examplesDir() + "/cube.obj");
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    auto geo = computeGeometry(loaded.mesh);
    ASSERT_TRUE(geo.status.ok());
    ParameterizeOptions po;
    po.quad_size = 2.0 / 3;  // cube.obj spans [-1, 1]³: 54 quads
    auto r = quadrangulate(loaded.mesh, geo.geometry, test::axisAlignedField(loaded.mesh, geo.geometry), po);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    cases.push_back({"cube", std::move(loaded.mesh), std::move(r.map), 54});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    auto geo = computeGeometry(c.mesh);
    ASSERT_TRUE(geo.status.ok());
    const QuadExtractionResult base = extractQuads(c.mesh, geo.geometry, c.map);
    ASSERT_TRUE(base.status.ok()) << base.status.message;
    EXPECT_EQ(base.quads.quads.size(), c.quads);
    EXPECT_TRUE(base.mapProblems.empty()) << test::problemCounts(base.mapProblems);
    for (double size : {1e-9, 1e-8, 1e-7})
      for (unsigned seed = 1; seed <= 4; ++seed) {
        int kept = 0;
        const SeamlessMap moved = test::perturbMap(c.mesh, c.map, size, seed, &kept);
        const QuadExtractionResult r = extractQuads(c.mesh, geo.geometry, moved);
        ASSERT_TRUE(r.status.ok()) << r.status.message;
        const test::ExtractionDifference d = test::compareExtractions(base, r, 1e-6 * geo.geometry.bboxDiagonal);
        EXPECT_TRUE(test::identical(d)) << "offset " << size << " seed " << seed << ": " << d.summary;
        EXPECT_TRUE(r.repairs.empty());
        EXPECT_EQ(kept, c.name == "cube" ? 8 : 0);  // the cube's corners are singular: not moved
      }
  }
}

}  // namespace
}  // namespace mf
