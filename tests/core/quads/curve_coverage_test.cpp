// measureCurveCoverage on hand-made quad meshes over small inputs: a flat square (four boundary
// curves, corners at its corners), the same square folded by 90° along x = 1 (a sharp feature from
// boundary to boundary), and a 12-gon (one closed boundary curve). The quads are a 2×2 grid on the
// square's vertices (or one quad on the 12-gon's); moving one quad vertex off a curve, or a quad
// edge across an arc, must make exactly the gaps the definition says, on the faces there, with
// the causes the parameterization's record and the repair patches give.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/quads/curve_coverage.h"
#include "mesh_builders.h"

namespace mf {
namespace {

// 3×3 vertices (i, j) → index 3j + i, two triangles per unit cell; folded: x > 1 turns down into z.
Mesh square(bool folded) {
  std::vector<Vec3> p;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) p.push_back(folded && i == 2 ? Vec3(1, j, -1) : Vec3(i, j, 0));
  std::vector<std::array<int, 3>> f;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      int a = 3 * j + i, b = a + 1, c = a + 4, d = a + 3;
      f.push_back({a, b, c});
      f.push_back({a, c, d});
    }
  return test::makeMesh(p, f);
}

// The 2×2 quads on the input's vertices; each quad vertex's source face is one that holds it.
QuadMesh gridQuads(const Mesh& mesh) {
  QuadMesh q;
  for (auto v : mesh.vertices()) {
    q.positions.push_back(vertexPosition(mesh, v));
    q.sourceFace.push_back(mesh.cvf_begin(v)->idx());
  }
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      int a = 3 * j + i;
      q.quads.push_back({a, a + 1, a + 4, a + 3});
    }
  return q;
}

// A parameterization's record (ParameterizeResult::curveEdgeState) with the square's boundary edges
// on coordinate `axis` = 0 freed (axis 1: the bottom side, axis 0: the left side).
std::vector<char> freedSide(const Mesh& m, const Geometry& g, int axis) {
  std::vector<char> state(m.n_edges(), kCurveEdgeIsoLine);
  for (auto eh : m.edges()) {
    auto h = m.halfedge_handle(eh, 0);
    if (g.boundary[eh.idx()] && vertexPosition(m, m.from_vertex_handle(h))[axis] == 0 &&
        vertexPosition(m, m.to_vertex_handle(h))[axis] == 0)
      state[eh.idx()] = kCurveEdgeFreed;
  }
  return state;
}

std::vector<int> sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(CurveCoverage, TheGridOnTheInputsVerticesHasNoGap) {
  for (bool folded : {false, true}) {
    Mesh m = square(folded);
    auto g = computeGeometry(m);
    ASSERT_TRUE(g.status.ok());
    CurveCoverage c = measureCurveCoverage(m, g.geometry, gridQuads(m));
    EXPECT_EQ(c.curves, folded ? 7u : 4u);  // folded: each side with the fold on it is two curves, and the fold
    EXPECT_EQ(c.gaps, 0u);
    EXPECT_EQ(c.curvesWithGaps, 0u);
    EXPECT_TRUE(c.faces.empty());
  }
}

TEST(CurveCoverage, AVertexMovedOffASideMakesOneGapOverItsTwoEdges) {
  Mesh m = square(false);
  auto g = computeGeometry(m);
  ASSERT_TRUE(g.status.ok());
  QuadMesh q = gridQuads(m);
  q.positions[1] = Vec3(1, 0.3, 0);  // the bottom side's midpoint, into the square
  CurveCoverage c = measureCurveCoverage(m, g.geometry, q);
  EXPECT_EQ(c.gaps, 1u);  // (0,0) and (2,0) follow each other on the bottom side, no quad edge joins them
  EXPECT_EQ(c.curvesWithGaps, 1u);
  EXPECT_EQ(c.gapEdges, 2u);
  EXPECT_EQ(sorted(c.faces), (std::vector<int>{0, 2}));  // the faces on the bottom row's boundary edges
  EXPECT_NEAR(c.length, 8.0, 1e-12);  // the four sides
  EXPECT_NEAR(c.gapLength, 2.0, 1e-12);
  ASSERT_EQ(c.polylines.size(), 1u);  // the bottom side from (0,0) through (1,0) to (2,0), in either direction
  ASSERT_EQ(c.polylines[0].size(), 3u);
  EXPECT_EQ(c.polylines[0][1], Vec3(1, 0, 0));
  EXPECT_EQ(c.polylines[0][0] + c.polylines[0][2], Vec3(2, 0, 0));
  EXPECT_EQ(c.gapEdgesOther, 2u);  // no parameterization said otherwise, no repair patch there
  // The causes: the parameterization's word for the edges first, then a repair patch beside the gap.
  CurveCoverage freed = measureCurveCoverage(m, g.geometry, q, freedSide(m, g.geometry, 1));
  EXPECT_EQ(freed.gapEdgesFreed, 2u);
  EXPECT_EQ(freed.gapEdgesOther + freed.gapEdgesDropped + freed.gapEdgesInRepairs, 0u);
  q.patch = {0, -1, -1, -1};  // the bottom-left quad is a repair patch's: it holds (0, 0), an end of the gap
  CurveCoverage repaired = measureCurveCoverage(m, g.geometry, q);
  EXPECT_EQ(repaired.gapEdgesInRepairs, 2u);
  EXPECT_EQ(repaired.gapEdgesOther, 0u);
}

TEST(CurveCoverage, AMissingCornerIsAGapOnBothItsSides) {
  Mesh m = square(false);
  auto g = computeGeometry(m);
  ASSERT_TRUE(g.status.ok());
  QuadMesh q = gridQuads(m);
  q.positions[0] = Vec3(0.2, 0.2, 0);
  CurveCoverage c = measureCurveCoverage(m, g.geometry, q);
  EXPECT_EQ(c.gaps, 2u);  // the bottom and the left side each miss their end at (0,0)
  EXPECT_EQ(c.curvesWithGaps, 2u);
  EXPECT_EQ(c.gapEdges, 2u);
  EXPECT_NEAR(c.gapLength, 2.0, 1e-12);
  EXPECT_EQ(c.gapEdgesOther, 2u);
  // The left side freed: its gap is the parameterization's, and so is the bottom's, whose end at the
  // corner the freed side no longer holds on the grid.
  CurveCoverage freed = measureCurveCoverage(m, g.geometry, q, freedSide(m, g.geometry, 0));
  EXPECT_EQ(freed.gapEdgesFreed, 2u);
  EXPECT_EQ(freed.gapEdgesOther, 0u);
}

// The same gaps with the quad vertices at the sides' middle vertices a round-off off them, along the
// side either way (as interpolation leaves them, differently on each platform): each is at that
// curve vertex, so each gap is still the one edge from it to the corner.
TEST(CurveCoverage, AQuadVertexARoundOffFromACurveVertexIsAtIt) {
  Mesh m = square(false);
  auto g = computeGeometry(m);
  ASSERT_TRUE(g.status.ok());
  for (double shift : {1e-13, -1e-13}) {
    QuadMesh q = gridQuads(m);
    q.positions[0] = Vec3(0.2, 0.2, 0);
    q.positions[1] += Vec3(shift, 0, 0);  // (1, 0) on the bottom side
    q.positions[3] += Vec3(0, shift, 0);  // (0, 1) on the left side
    CurveCoverage c = measureCurveCoverage(m, g.geometry, q);
    EXPECT_EQ(c.gaps, 2u) << shift;
    EXPECT_EQ(c.gapEdges, 2u) << shift;
    EXPECT_NEAR(c.gapLength, 2.0, 1e-12) << shift;
  }
}

TEST(CurveCoverage, AFeatureLeftByItsMiddleVertexIsAGap) {
  Mesh m = square(true);
  auto g = computeGeometry(m);
  ASSERT_TRUE(g.status.ok());
  std::size_t features = 0;
  for (const auto& curve : g.geometry.curves) features += !curve.boundary;
  ASSERT_EQ(features, 1u);
  QuadMesh q = gridQuads(m);
  q.positions[4] = Vec3(0.8, 1, 0);  // (1, 1, 0), on the fold, moved onto the flat half
  CurveCoverage c = measureCurveCoverage(m, g.geometry, q);
  EXPECT_EQ(c.gaps, 1u);
  EXPECT_EQ(c.gapEdges, 2u);
  EXPECT_EQ(c.faces.size(), 4u);  // both sides of both fold edges
}

// A fan of 12 triangles around the centre of a unit 12-gon: one closed boundary curve (it turns by
// 30° at each vertex, no corner). Quads on its vertices: a square on every third one follows it
// (each edge spans 90° of the circle, the curve strays by 1 − cos 45° = 0.29 from a chord of
// √2, 0.21 of it); a quad on every fourth one (and the centre) cuts across it (120°: 0.5 against
// √3, 0.29 of it) twice, and misses the third stretch.
TEST(CurveCoverage, AQuadEdgeThatCutsAcrossACurvedBoundaryIsAGap) {
  std::vector<Vec3> p{Vec3::Zero()};
  std::vector<std::array<int, 3>> f;
  for (int k = 0; k < 12; ++k) {
    p.push_back(Vec3(std::cos(k * kPi / 6), std::sin(k * kPi / 6), 0));
    f.push_back({0, 1 + k, 1 + (k + 1) % 12});
  }
  Mesh m = test::makeMesh(p, f);
  auto g = computeGeometry(m);
  ASSERT_TRUE(g.status.ok());
  ASSERT_EQ(g.geometry.curves.size(), 1u);
  ASSERT_TRUE(g.geometry.curves[0].closed);
  auto quadOn = [&](std::array<int, 4> verts) {  // mesh vertices → a one-quad mesh
    QuadMesh q;
    for (int v : verts) {
      q.positions.push_back(p[v]);
      q.sourceFace.push_back(v == 0 ? 0 : v - 1);  // face v − 1 holds boundary vertex v
    }
    q.quads.push_back({0, 1, 2, 3});
    return q;
  };
  EXPECT_EQ(measureCurveCoverage(m, g.geometry, quadOn({1, 4, 7, 10})).gaps, 0u);
  CurveCoverage c = measureCurveCoverage(m, g.geometry, quadOn({1, 5, 9, 0}));
  EXPECT_EQ(c.gaps, 3u);
  EXPECT_EQ(c.gapEdges, 12u);
}

TEST(CurveCoverage, NoCurvesNothingToCover) {
  Mesh m = test::icosphere(1, 1);
  auto g = computeGeometry(m);
  ASSERT_TRUE(g.status.ok());
  ASSERT_TRUE(g.geometry.curves.empty());
  CurveCoverage c = measureCurveCoverage(m, g.geometry, QuadMesh{});
  EXPECT_EQ(c.curves, 0u);
  EXPECT_EQ(c.gaps, 0u);
}

}  // namespace
}  // namespace mf
