// Issue 6's output properties over real meshes: pure quad, manifold, closed where the input is,
// min scaled Jacobian > 0, and every boundary and feature curve on quad edges (checked here against
// the input's curves, not by measureQuadQuality); and "the pipeline never returns a mesh with holes
// without saying so", as a property over deliberately bad maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "core/field/connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/quads/extract_quads.h"
#include "core/quads/quadrangulate.h"
#include "core/quads/repair_quad_holes.h"
#include "quad_test_fields.h"
#include "test_meshes.h"

namespace mf {
namespace {

struct MeshCheck {
  bool manifold = true;     // no directed edge twice, one fan per vertex
  std::size_t openEdges = 0;
  double minScaledJacobian = 1e300;
  std::size_t curvesOffEdges = 0;  // consecutive on-curve quad vertices not joined by a quad edge
  std::size_t curvesMissed = 0;    // curves with too few quad vertices on them
  std::string firstCurveFailure;
};

// Independent of the extraction: directed-edge counts, fans by union of corners that share an
// edge, corner sines signed by the input normal at the vertices' source faces, and the curves:
// quad vertices lying on a curve edge (distance below tol) are ordered along the curve; each
// consecutive pair must be a quad edge.
MeshCheck check(const Mesh& mesh, const Geometry& g, const QuadMesh& q) {
  MeshCheck c;
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : q.quads)
    for (int k = 0; k < 4; ++k) ++directed[{f[k], f[(k + 1) % 4]}];
  std::set<std::pair<int, int>> undirected;
  for (const auto& [e, n] : directed) {
    if (n > 1) c.manifold = false;
    if (!directed.count({e.second, e.first})) ++c.openEdges;
    undirected.insert({std::min(e.first, e.second), std::max(e.first, e.second)});
  }
  std::map<int, std::vector<std::pair<int, int>>> corners;
  for (const auto& f : q.quads)
    for (int k = 0; k < 4; ++k) corners[f[k]].push_back({f[(k + 3) % 4], f[(k + 1) % 4]});
  for (auto& [v, cs] : corners) {
    std::vector<int> parent(cs.size());
    for (std::size_t i = 0; i < cs.size(); ++i) parent[i] = static_cast<int>(i);
    std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
    for (std::size_t i = 0; i < cs.size(); ++i)
      for (std::size_t j = 0; j < cs.size(); ++j)
        if (cs[i].second == cs[j].first) parent[find(static_cast<int>(i))] = find(static_cast<int>(j));
    std::set<int> roots;
    for (std::size_t i = 0; i < cs.size(); ++i) roots.insert(find(static_cast<int>(i)));
    if (roots.size() > 1) c.manifold = false;
  }
  for (const auto& f : q.quads) {
    Vec3 surface = Vec3::Zero();
    for (int v : f) surface += g.normal[q.sourceFace[v]];
    Vec3 n = (q.positions[f[2]] - q.positions[f[0]]).cross(q.positions[f[3]] - q.positions[f[1]]);
    n = n.norm() > 0 ? Vec3(n.normalized()) : surface;
    if (n.dot(surface) < 0) n = -n;
    for (int k = 0; k < 4; ++k) {
      Vec3 p = q.positions[f[k]], a = q.positions[f[(k + 1) % 4]] - p, b = q.positions[f[(k + 3) % 4]] - p;
      c.minScaledJacobian = std::min(c.minScaledJacobian, a.cross(b).dot(n) / (a.norm() * b.norm()));
    }
  }
  // Quad vertices on curve edges. A vertex on a curve lies on an edge of its source face or at a
  // vertex of it, so the curve edges around that face's vertices are the candidates. The tolerance:
  // vertices are interpolated in double precision from barycentric coordinates, so their distance
  // to the edge is round-off, ~1e-12 of the size; 1e-7 of the bbox diagonal is far above it and far
  // below any quad edge length.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (auto v : mesh.vertices()) lo = lo.cwiseMin(vertexPosition(mesh, v)), hi = hi.cwiseMax(vertexPosition(mesh, v));
  const double tol = 1e-7 * (hi - lo).norm();
  std::map<int, std::vector<std::pair<double, int>>> onEdge;  // curve edge → (t along halfedge(e, 0), quad vertex)
  std::set<int> used;
  for (const auto& f : q.quads) used.insert(f.begin(), f.end());
  for (int v : used) {
    std::set<int> candidates;
    for (auto fv : mesh.fv_range(Mesh::FaceHandle(q.sourceFace[v])))
      for (auto h : mesh.voh_range(fv)) {
        int e = mesh.edge_handle(h).idx();
        if (g.boundary[e] || g.feature[e]) candidates.insert(e);
      }
    for (int e : candidates) {
      auto h = mesh.halfedge_handle(Mesh::EdgeHandle(e), 0);
      Vec3 a = vertexPosition(mesh, mesh.from_vertex_handle(h)), b = vertexPosition(mesh, mesh.to_vertex_handle(h));
      double t = std::clamp((q.positions[v] - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      if ((a + t * (b - a) - q.positions[v]).norm() < tol) onEdge[e].push_back({t, v});
    }
  }
  for (const FeatureCurve& curve : g.curves) {
    std::vector<int> seq;
    for (int hi_ : curve.halfedges) {
      Mesh::HalfedgeHandle h(hi_);
      int e = mesh.edge_handle(h).idx();
      auto pts = onEdge[e];
      const bool reversed = h != mesh.halfedge_handle(Mesh::EdgeHandle(e), 0);
      for (auto& [t, v] : pts) t = reversed ? 1 - t : t;
      std::sort(pts.begin(), pts.end());
      for (auto& [t, v] : pts)
        if (seq.empty() || seq.back() != v) seq.push_back(v);
    }
    if (curve.closed && seq.size() > 1 && seq.front() == seq.back()) seq.pop_back();
    if (seq.size() < (curve.closed ? 3u : 2u)) {
      ++c.curvesMissed;
      if (c.firstCurveFailure.empty())
        c.firstCurveFailure = "curve of " + std::to_string(curve.halfedges.size()) + " edges has " +
                              std::to_string(seq.size()) + " quad vertices on it";
      continue;
    }
    const std::size_t pairs = curve.closed ? seq.size() : seq.size() - 1;
    for (std::size_t i = 0; i < pairs; ++i) {
      int a = seq[i], b = seq[(i + 1) % seq.size()];
      if (!undirected.count({std::min(a, b), std::max(a, b)})) {
        ++c.curvesOffEdges;
        if (c.firstCurveFailure.empty())
          c.firstCurveFailure = "quad vertices " + std::to_string(a) + " and " + std::to_string(b) +
                                " follow each other on a curve of " + std::to_string(curve.halfedges.size()) +
                                " edges without a quad edge between them";
      }
    }
  }
  return c;
}

bool wanted(const std::string& path) {
  for (const char* name : {"fandisk.off", "rockerarm.obj", "camelhead.off", "flat_plate_holes.off", "bunny.off",
                           "bob_small.obj", "cube.obj", "spot.obj"})
    if (path.size() >= std::strlen(name) && path.compare(path.size() - std::strlen(name), std::string::npos, name) == 0)
      return true;
  return false;
}

// The list (fandisk, rockerarm, camelhead, flat_plate_holes, bunny, bob_small; the
// examples without ../shared/meshes) with the cheap design the brief allows: the smoothest
// Euclidean cross field aligned to the features and boundaries (no metric stage), about 1000
// quads. Every output must be a valid pure-quad mesh with its curves on quad edges.
TEST(QuadCurves, OutputIsValidWithBoundariesAndFeaturesOnQuadEdges) {
  for (const std::string& path : test::testMeshes(test::MeshSet::All)) {
    if (!wanted(path)) continue;
    SCOPED_TRACE(path);
    auto loaded = loadMeshFromFile(path);
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    auto geo = computeGeometry(loaded.mesh);
    ASSERT_TRUE(geo.status.ok());
    const Geometry& g = geo.geometry;
    FieldOptions fo;
    fo.symmetry = 4;
    auto field = solveField(loaded.mesh, g, euclideanConnection(g), test::featureAlignedConstraints(loaded.mesh, g), fo);
    ASSERT_TRUE(field.status.ok()) << field.status.message;
    ParameterizeOptions po;
    po.target_quads = 1000;
    auto r = quadrangulate(loaded.mesh, g, field.field, po);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    for (const auto& p : r.problems) ADD_FAILURE() << p.kind << ": " << p.message;
    EXPECT_TRUE(r.quality.pureQuad);
    MeshCheck c = check(loaded.mesh, g, r.quads);
    EXPECT_TRUE(c.manifold);
    EXPECT_EQ(c.openEdges == 0, loaded.report.boundary_loops == 0) << c.openEdges << " open quad edges";
    EXPECT_GT(c.minScaledJacobian, 0.0);
    // Curves the parameterization left off the grid (reported in droppedIsoLines) are not
    // guaranteed; with none dropped every curve must be on quad edges.
    if (r.droppedIsoLines == 0) {
      EXPECT_EQ(c.curvesOffEdges, 0u) << c.firstCurveFailure;
      EXPECT_EQ(c.curvesMissed, 0u) << c.firstCurveFailure;
      EXPECT_EQ(r.curves.gaps, 0u);
    }
    // The report's own measure (curve_coverage.h) finds at least what this check finds: each pair
    // off the quad edges is one of its gaps, each missed curve one more.
    EXPECT_GE(r.curves.gaps, c.curvesOffEdges + c.curvesMissed);
    std::printf("[curves] %s: %zu quads, %zu repaired regions, min SJ %.3f, %zu curves, %zu off edges, %zu missed, %d dropped iso-lines, %zu gaps reported\n",
                path.c_str(), r.quality.count, r.repairs.size(), c.minScaledJacobian, g.curves.size(), c.curvesOffEdges,
                c.curvesMissed, r.droppedIsoLines, r.curves.gaps);
  }
}

// Bad maps: the exact grid map uv = (x, y)/h of a flat square, with random fold-overs (vertices'
// uv moved by up to 1.5 cells, i.e. about 2.5 vertex spacings) at increasing density, up to every
// vertex moved. Whatever the repair manages, the output never has a hole the result does not
// name: an open quad edge off the square's sides is a hole, and then a problem must say where
// (with faces); with no problem there is no such edge and every corner is positive.
TEST(QuadCurves, NeverAHoleWithoutSayingSo) {
  const int n = 20;
  const double size = 1.0, h = size / 12;
  Mesh mesh;
  std::vector<Mesh::VertexHandle> vh;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) vh.push_back(mesh.add_vertex(Mesh::Point(size * i / n, size * j / n, 0)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      auto a = vh[j * (n + 1) + i], b = vh[j * (n + 1) + i + 1], c = vh[(j + 1) * (n + 1) + i + 1], d = vh[(j + 1) * (n + 1) + i];
      mesh.add_face(a, b, c), mesh.add_face(a, c, d);
    }
  auto geo = computeGeometry(mesh);
  ASSERT_TRUE(geo.status.ok());
  const Geometry& g = geo.geometry;
  const SeamlessMap clean = test::planarMap(mesh, h);
  // On a side of the square: a coordinate at 0 or `size` (round-off of the interpolation only).
  auto onSide = [&](const Vec3& p, int axis) { return std::abs(p[axis]) < 1e-9 || std::abs(p[axis] - size) < 1e-9; };
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pickVertex(0, static_cast<int>(mesh.n_vertices()) - 1);
  std::uniform_real_distribution<double> shift(-1.5, 1.5);
  for (int folds : {1, 3, 10, 30, 100, -1}) {
    SCOPED_TRACE("folds " + std::to_string(folds));
    SeamlessMap m = clean;
    const int moves = folds < 0 ? static_cast<int>(mesh.n_vertices()) : folds;
    for (int i = 0; i < moves; ++i) {
      int v = folds < 0 ? i : pickVertex(rng);
      Vec2 s(shift(rng), shift(rng));
      for (auto f : mesh.vf_range(Mesh::VertexHandle(v))) {
        auto fc = faceCorners(mesh, f);
        for (int k = 0; k < 3; ++k)
          if (fc[k] == v) m.uv[f.idx()][k] += s;
      }
    }
    auto ex = extractQuads(mesh, g, m);
    ASSERT_TRUE(ex.status.ok()) << ex.status.message;
    MeshCheck c = check(mesh, g, ex.quads);
    EXPECT_TRUE(c.manifold);
    std::map<std::pair<int, int>, int> directed;
    for (const auto& f : ex.quads.quads)
      for (int k = 0; k < 4; ++k) ++directed[{f[k], f[(k + 1) % 4]}];
    std::size_t holeEdges = 0;
    for (const auto& [e, count] : directed) {
      if (directed.count({e.second, e.first})) continue;
      const Vec3 &a = ex.quads.positions[e.first], &b = ex.quads.positions[e.second];
      if (!((onSide(a, 0) && onSide(b, 0) && std::abs(a.x() - b.x()) < 1e-9) ||
            (onSide(a, 1) && onSide(b, 1) && std::abs(a.y() - b.y()) < 1e-9)))
        ++holeEdges;
    }
    if (holeEdges > 0 || ex.quads.quads.empty()) {
      ASSERT_FALSE(ex.problems.empty()) << holeEdges << " hole edges, no problem reported";
      for (const auto& p : ex.problems) EXPECT_FALSE(p.faces.empty()) << p.kind;
    } else {
      EXPECT_TRUE(ex.problems.empty());
      EXPECT_GT(c.minScaledJacobian, 0.0);
      EXPECT_EQ(c.curvesOffEdges + c.curvesMissed, 0u) << c.firstCurveFailure;  // the square's sides on quad edges
    }
    std::printf("[holes] %d folds: %zu quads, %zu repairs, %zu problems, %zu hole edges, min SJ %.3f\n", folds,
                ex.quads.quads.size(), ex.repairs.size(), ex.problems.size(), holeEdges, c.minScaledJacobian);
  }
}

}  // namespace
}  // namespace mf
