// snapQuadsToCurves on hand-made quad meshes. A unit cube's own n×n grid per side (quads on the
// input's vertices) with every vertex of its 12 feature edges moved 0.3 cells off the edge onto one
// of its two sides, and each corner 0.3 cells along two sides (0.42 cells from it): every edge is
// then a whole-curve gap, and the grid line beside it is a path along it without a turn, so the
// snap must bring the grid back. A flat square with a crease of its own (a curve given by hand)
// that fades out at both ends, 0.3 cells beside a grid line: its dangling ends need no grid point,
// so the line's vertices go to their closest points on it. A roof whose ridge runs along the diagonal of an axis-aligned grid
// of quads: the quad vertices on the ridge are joined only by two edges of one quad (a staircase),
// so nothing may move. A square's corner the quads cut across (its quad vertex slid along one side):
// the vertex slides back onto it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/quads/curve_coverage.h"
#include "core/quads/quad_quality.h"
#include "core/quads/snap_to_curves.h"
#include "mesh_builders.h"
#include "quad_test_fields.h"

namespace mf {
namespace {

constexpr double kOff = 0.3;  // cells

// The input face holding p (a point on the surface), found among all faces.
int faceHolding(const Mesh& mesh, const Vec3& p) {
  int best = -1;
  double bestD = 1e300;
  for (auto f : mesh.faces()) {
    std::array<Vec3, 3> t;
    int i = 0;
    for (auto v : mesh.fv_range(f)) t[i++] = vertexPosition(mesh, v);
    const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]);
    double outside = std::abs((p - t[0]).dot(n.normalized()));  // off the plane
    for (int k = 0; k < 3; ++k) outside = std::max(outside, -(t[(k + 1) % 3] - t[k]).cross(p - t[k]).dot(n.normalized()));
    if (outside < bestD) bestD = outside, best = f.idx();
  }
  return best;
}

// The quads of a grid of cols × rows cells, vertex (i, j) at at(i, j) with index (cols + 1)·j + i;
// no source faces (set them once the positions are final).
template <class At>
QuadMesh gridOfQuads(int cols, int rows, At at) {
  QuadMesh q;
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i <= cols; ++i) q.positions.push_back(at(i, j));
  const int w = cols + 1;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) q.quads.push_back({w * j + i, w * j + i + 1, w * (j + 1) + i + 1, w * (j + 1) + i});
  return q;
}

struct CubeGrid {
  Mesh mesh;
  QuadMesh quads;                           // the grid on the mesh's vertices
  std::vector<std::array<int, 3>> lattice;  // per vertex its integer coordinates, 0..n
};

// The cube [0, 1]³, n cells a side, each cell a quad of the grid and two triangles of the mesh.
CubeGrid cubeGrid(int n) {
  CubeGrid c;
  std::map<std::array<int, 3>, int> index;
  std::vector<Vec3> points;
  auto vertex = [&](const std::array<int, 3>& x) {
    auto [it, added] = index.try_emplace(x, static_cast<int>(points.size()));
    if (added) points.push_back(Vec3(x[0], x[1], x[2]) / n), c.lattice.push_back(x);
    return it->second;
  };
  std::vector<std::array<int, 3>> triangles;
  for (int a = 0; a < 3; ++a)
    for (int side : {0, n}) {
      const int b = (a + 1) % 3, d = (a + 2) % 3;  // e_b × e_d = e_a
      for (int u = 0; u < n; ++u)
        for (int v = 0; v < n; ++v) {
          auto at = [&](int du, int dv) {
            std::array<int, 3> x{};
            x[a] = side, x[b] = u + du, x[d] = v + dv;
            return vertex(x);
          };
          std::array<int, 4> q{at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
          if (side == 0) std::swap(q[1], q[3]);  // counter-clockwise seen from outside
          c.quads.quads.push_back(q);
          triangles.push_back({q[0], q[1], q[2]});
          triangles.push_back({q[0], q[2], q[3]});
        }
    }
  c.mesh = test::makeMesh(points, triangles);
  c.quads.positions = points;
  for (auto v : c.mesh.vertices()) c.quads.sourceFace.push_back(c.mesh.cvf_begin(v)->idx());
  return c;
}

// The cube's grid with its edges' vertices moved off them (see the file comment).
QuadMesh movedOffTheEdges(const CubeGrid& c, int n) {
  QuadMesh q = c.quads;
  for (std::size_t v = 0; v < c.lattice.size(); ++v) {
    std::vector<int> onSide;  // the axes on which the vertex is at 0 or n
    for (int a = 0; a < 3; ++a)
      if (c.lattice[v][a] == 0 || c.lattice[v][a] == n) onSide.push_back(a);
    if (onSide.size() < 2) continue;
    for (std::size_t k = 0; k + 1 < onSide.size(); ++k) {
      const int a = onSide[k];
      q.positions[v][a] += (c.lattice[v][a] == 0 ? kOff : -kOff) / n;
    }
    q.sourceFace[v] = faceHolding(c.mesh, q.positions[v]);
  }
  return q;
}

TEST(SnapToCurves, BringsTheGridBackOntoTheCubesEdges) {
  const int n = 4;
  CubeGrid c = cubeGrid(n);
  auto g = computeGeometry(c.mesh);
  ASSERT_TRUE(g.status.ok());
  ASSERT_EQ(g.geometry.curves.size(), 12u);
  ASSERT_EQ(measureCurveCoverage(c.mesh, g.geometry, c.quads).gaps, 0u);

  QuadMesh q = movedOffTheEdges(c, n);
  const CurveCoverage before = measureCurveCoverage(c.mesh, g.geometry, q);
  EXPECT_EQ(before.gaps, 12u);  // no quad vertex on any edge: each a whole-curve gap
  std::vector<double> jacobianBefore;
  for (int i = 0; i < static_cast<int>(q.quads.size()); ++i) jacobianBefore.push_back(quadMinScaledJacobian(g.geometry, q, i));

  CurveCoverage coverage;
  const SnapToCurvesResult r = snapQuadsToCurves(c.mesh, g.geometry, q, {}, coverage);
  EXPECT_EQ(r.stretches, 12u);
  EXPECT_EQ(r.vertices, 8u + 12u * (n - 1));  // the corners and every edge's inner vertices
  EXPECT_LE(r.maxMoveCells, SnapToCurvesOptions{}.end_cells);  // the corners move farthest (cells: the
                                                                 // mean quad edge at a path's ends)
  const CurveCoverage after = measureCurveCoverage(c.mesh, g.geometry, q);
  EXPECT_EQ(after.gaps, 0u);
  EXPECT_EQ(after.gapEdges, 0u);
  EXPECT_EQ(coverage.gaps, after.gaps);  // the coverage it returns is the snapped quads'
  EXPECT_EQ(coverage.curves, after.curves);
  // The corners onto the corners; each grid line moved sideways onto its edge: every vertex back on
  // its lattice point, every quad a square again.
  for (std::size_t v = 0; v < q.positions.size(); ++v)
    EXPECT_LT((q.positions[v] - c.quads.positions[v]).norm(), 1e-12) << "vertex " << v;
  for (int i = 0; i < static_cast<int>(q.quads.size()); ++i) {
    EXPECT_GE(quadMinScaledJacobian(g.geometry, q, i), jacobianBefore[i]) << "quad " << i;
    EXPECT_GT(quadMinScaledJacobian(g.geometry, q, i), 1 - 1e-12) << "quad " << i;
  }
  // Every moved vertex's source face holds it.
  for (std::size_t v = 0; v < q.positions.size(); ++v) {
    int i = 0;
    std::array<Vec3, 3> t;
    for (auto fv : c.mesh.fv_range(Mesh::FaceHandle(q.sourceFace[v]))) t[i++] = vertexPosition(c.mesh, fv);
    EXPECT_LT(std::abs((q.positions[v] - t[0]).dot((t[1] - t[0]).cross(t[2] - t[0]).normalized())), 1e-12);
  }
}

TEST(SnapToCurves, WithoutCurvesItMovesNothing) {
  const int n = 4;
  CubeGrid c = cubeGrid(n);
  auto g = computeGeometry(c.mesh);
  ASSERT_TRUE(g.status.ok());
  QuadMesh q = movedOffTheEdges(c, n);
  const std::vector<Vec3> given = q.positions;
  Geometry noCurves = g.geometry;
  noCurves.curves.clear();
  CurveCoverage coverage;
  EXPECT_EQ(snapQuadsToCurves(c.mesh, noCurves, q, {}, coverage).vertices, 0u);
  EXPECT_EQ(q.positions, given);
}

TEST(SnapToCurves, ACurveWithDanglingEndsTakesTheGridLineBesideIt) {
  Mesh mesh = test::flatGrid(8, 4.0);  // spacing 0.5
  auto g = computeGeometry(mesh);
  ASSERT_TRUE(g.status.ok());
  ASSERT_TRUE(std::all_of(g.geometry.curves.begin(), g.geometry.curves.end(), [](const FeatureCurve& c) { return c.boundary; }));
  auto vertexAt = [&](double x, double y) {
    Mesh::VertexHandle at;
    for (auto v : mesh.vertices())
      if ((vertexPosition(mesh, v) - Vec3(x, y, 0)).norm() < 1e-12) at = v;
    return at;
  };
  FeatureCurve crease;  // y = 2 from x = 1 to x = 3: four mesh edges
  for (double x = 1; x < 3; x += 0.5) {
    const auto h = mesh.find_halfedge(vertexAt(x, 2), vertexAt(x + 0.5, 2));
    ASSERT_TRUE(h.is_valid());
    crease.halfedges.push_back(h.idx());
  }
  g.geometry.curves.push_back(crease);
  // The 4×4 grid of unit quads over the square, its row y = 2 at y = 2.3.
  QuadMesh q = gridOfQuads(4, 4, [](int i, int j) { return Vec3(i, j == 2 ? 2 + kOff : j, 0); });
  for (const Vec3& p : q.positions) q.sourceFace.push_back(faceHolding(mesh, p));
  EXPECT_EQ(measureCurveCoverage(mesh, g.geometry, q).gaps, 1u);  // no quad vertex on it

  CurveCoverage coverage;
  const SnapToCurvesResult r = snapQuadsToCurves(mesh, g.geometry, q, {}, coverage);
  EXPECT_EQ(r.stretches, 1u);
  EXPECT_EQ(r.vertices, 3u);  // (1, 2.3), (2, 2.3), (3, 2.3)
  EXPECT_EQ(measureCurveCoverage(mesh, g.geometry, q).gaps, 0u);
  for (int i = 0; i <= 4; ++i)  // the crease's part of the row on it, the rest where it was
    EXPECT_LT((q.positions[10 + i] - Vec3(i, i >= 1 && i <= 3 ? 2 : 2 + kOff, 0)).norm(), 1e-12) << i;
}

// A square's boundary corner the quads cut across: the 4×4 grid of unit quads over [0, 4]², its
// corner vertex slid along the bottom side to (0.3, 0). The bottom curve's stretch from the corner
// (0.3 long) and the left curve's (1 long) are gaps; the nearer vertex, the one 0.3 away, slides
// back onto the corner, and the left curve's stretch then finds the corner taken.
TEST(SnapToCurves, ABoundaryCornerTakesTheQuadVertexNearestItAlongTheBoundary) {
  Mesh mesh = test::flatGrid(8, 4.0);  // spacing 0.5
  auto g = computeGeometry(mesh);
  ASSERT_TRUE(g.status.ok());
  ASSERT_EQ(g.geometry.curves.size(), 4u);
  QuadMesh q = gridOfQuads(4, 4, [](int i, int j) { return Vec3(i, j, 0); });
  const std::vector<Vec3> grid = q.positions;
  q.positions[0] = Vec3(kOff, 0, 0);
  for (const Vec3& p : q.positions) q.sourceFace.push_back(faceHolding(mesh, p));
  const CurveCoverage before = measureCurveCoverage(mesh, g.geometry, q);
  EXPECT_EQ(before.gaps, 2u);
  EXPECT_EQ(before.curvesWithGaps, 2u);

  CurveCoverage coverage;
  const SnapToCurvesResult r = snapQuadsToCurves(mesh, g.geometry, q, {}, coverage);
  EXPECT_EQ(r.stretches, 1u);
  EXPECT_EQ(r.vertices, 1u);
  EXPECT_NEAR(r.maxMoveCells, kOff / ((1 - kOff) + std::hypot(kOff, 1)) * 2, 1e-12);  // cell: its two edges' mean
  EXPECT_EQ(coverage.gaps, 0u);
  EXPECT_EQ(measureCurveCoverage(mesh, g.geometry, q).gaps, 0u);
  for (std::size_t v = 0; v < q.positions.size(); ++v) EXPECT_LT((q.positions[v] - grid[v]).norm(), 1e-12) << v;
  for (int i = 0; i < static_cast<int>(q.quads.size()); ++i) EXPECT_GT(quadMinScaledJacobian(g.geometry, q, i), 1 - 1e-12) << i;
}

// The crease y = 3 from x = 0.5 to 5.5 on a 6 × 6 square, the grid's rows y = j + 1.8 − 0.3·i
// (columns x = i): row 2 falls from 3.5 at x = 1 to 2.3 at x = 5, row 3 from 4.5 to 3.3. Their
// vertices at x = 1 (row 2) and x = 5 (row 3) are put on the crease: a gap of 8 mesh edges between
// them, which no grid line follows without a turn. Row 2 follows it from x = 1 up to x = 4, half a
// cell short of x = 5 at the least; from x = 5 row 3 would have to pass x = 4.5 to reach a cell
// along, so it stays: 2 mesh edges are left, from x = 4 to 5.
TEST(SnapToCurves, AStaircaseKeepsTheGridLineAlongTheCurveUpToItsStep) {
  Mesh mesh = test::flatGrid(12, 6.0);  // spacing 0.5
  auto g = computeGeometry(mesh);
  ASSERT_TRUE(g.status.ok());
  auto vertexAt = [&](double x, double y) {
    Mesh::VertexHandle at;
    for (auto v : mesh.vertices())
      if ((vertexPosition(mesh, v) - Vec3(x, y, 0)).norm() < 1e-12) at = v;
    return at;
  };
  FeatureCurve crease;
  for (double x = 0.5; x < 5.5; x += 0.5) crease.halfedges.push_back(mesh.find_halfedge(vertexAt(x, 3), vertexAt(x + 0.5, 3)).idx());
  g.geometry.curves = {crease};  // the grid does not reach the square's top side: its boundary curves are left out
  auto index = [](int i, int j) { return 7 * j + i; };
  QuadMesh q = gridOfQuads(6, 4, [](int i, int j) { return Vec3(i, j + 1.8 - 0.3 * i, 0); });
  q.positions[index(1, 2)].y() = 3;
  q.positions[index(5, 3)].y() = 3;
  for (const Vec3& p : q.positions) q.sourceFace.push_back(faceHolding(mesh, p));
  const CurveCoverage before = measureCurveCoverage(mesh, g.geometry, q);
  ASSERT_EQ(before.gaps, 1u);
  EXPECT_EQ(before.gapEdges, 8u);

  CurveCoverage coverage;
  const SnapToCurvesResult r = snapQuadsToCurves(mesh, g.geometry, q, {}, coverage);
  EXPECT_EQ(r.stretches, 1u);
  EXPECT_EQ(r.vertices, 3u);
  for (int i = 2; i <= 4; ++i) EXPECT_LT((q.positions[index(i, 2)] - Vec3(i, 3, 0)).norm(), 1e-12) << i;
  EXPECT_LT((q.positions[index(4, 3)] - Vec3(4, 3.6, 0)).norm(), 1e-12);  // row 3 where it was
  const CurveCoverage after = measureCurveCoverage(mesh, g.geometry, q);
  EXPECT_EQ(after.gaps, 1u);
  EXPECT_EQ(after.gapEdges, 2u);
  EXPECT_EQ(coverage.gapEdges, after.gapEdges);
  for (int i = 0; i < static_cast<int>(q.quads.size()); ++i) EXPECT_GT(quadMinScaledJacobian(g.geometry, q, i), 0.3) << i;
}

// z = |x − y| over [0, 1]², n cells a side, each cell split along its (i, j)–(i+1, j+1) diagonal:
// the ridge x = y is a feature from corner to corner (the two planes meet at 109.5°).
TEST(SnapToCurves, LeavesARidgeAcrossTheGridAlone) {
  const int n = 6;
  std::vector<Vec3> points;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) points.push_back(Vec3(double(i) / n, double(j) / n, std::abs(double(i - j)) / n));
  std::vector<std::array<int, 3>> triangles;
  QuadMesh q;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, cc = a + n + 2, d = a + n + 1;
      triangles.push_back({a, b, cc});
      triangles.push_back({a, cc, d});
      q.quads.push_back({a, b, cc, d});
    }
  Mesh mesh = test::makeMesh(points, triangles);
  auto g = computeGeometry(mesh);
  ASSERT_TRUE(g.status.ok());
  int ridges = 0;
  for (const FeatureCurve& curve : g.geometry.curves) ridges += !curve.boundary;
  ASSERT_EQ(ridges, 1);
  q.positions = points;
  for (auto v : mesh.vertices()) q.sourceFace.push_back(mesh.cvf_begin(v)->idx());
  const CurveCoverage before = measureCurveCoverage(mesh, g.geometry, q);
  EXPECT_EQ(before.gaps, static_cast<std::size_t>(n));  // each ridge edge: a diagonal of a quad

  CurveCoverage coverage;
  const SnapToCurvesResult r = snapQuadsToCurves(mesh, g.geometry, q, {}, coverage);
  EXPECT_EQ(r.stretches, 0u);
  EXPECT_EQ(r.vertices, 0u);
  EXPECT_EQ(q.positions, points);
  EXPECT_EQ(measureCurveCoverage(mesh, g.geometry, q).gaps, before.gaps);
}

}  // namespace
}  // namespace mf
