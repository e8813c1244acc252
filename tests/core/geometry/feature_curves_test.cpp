// Feature curves (their structure over every test mesh is checked in geometry_test.cpp): the cube's 12 sharp edges, fandisk, and the
// geodesic curvature of circles (a flat disk's boundary, the rims of a capped cylinder).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "geometry_checks.h"
#include "mesh_builders.h"
#include "test_meshes.h"

namespace mf {

namespace test {

void checkCurveStructure(const Mesh& mesh, const Geometry& g) {
  std::vector<int> uses(mesh.n_edges(), 0);
  std::vector<bool> onCurveVertex(mesh.n_vertices(), false), onCurveHalfedge(mesh.n_halfedges(), false);
  for (const FeatureCurve& c : g.curves) {
    ASSERT_FALSE(c.halfedges.empty());
    for (std::size_t i = 0; i < c.halfedges.size(); ++i) {
      auto h = mesh.halfedge_handle(c.halfedges[i]);
      const int e = mesh.edge_handle(h).idx();
      ++uses[e];
      onCurveHalfedge[h.idx()] = onCurveHalfedge[mesh.opposite_halfedge_handle(h).idx()] = true;
      onCurveVertex[mesh.from_vertex_handle(h).idx()] = onCurveVertex[mesh.to_vertex_handle(h).idx()] = true;
      if (c.boundary) {
        EXPECT_TRUE(g.boundary[e]);
        EXPECT_FALSE(mesh.is_boundary(h)) << "boundary curves use the interior halfedges";
      } else {
        EXPECT_TRUE(g.feature[e]);
      }
      if (i + 1 < c.halfedges.size()) {
        auto next = mesh.halfedge_handle(c.halfedges[i + 1]);
        EXPECT_EQ(mesh.to_vertex_handle(h), mesh.from_vertex_handle(next)) << "curve is not a chain";
        EXPECT_FALSE(g.corner[mesh.to_vertex_handle(h).idx()]) << "a curve runs through a corner";
      }
    }
    auto first = mesh.halfedge_handle(c.halfedges.front()), last = mesh.halfedge_handle(c.halfedges.back());
    const auto start = mesh.from_vertex_handle(first), end = mesh.to_vertex_handle(last);
    if (c.closed) {
      EXPECT_EQ(start, end);
      EXPECT_FALSE(g.corner[start.idx()]);
    } else {
      EXPECT_TRUE(g.corner[start.idx()]);
      EXPECT_TRUE(g.corner[end.idx()]);
    }
  }
  int missed = 0, twice = 0;
  for (auto e : mesh.edges()) {
    const bool curveEdge = g.boundary[e.idx()] || g.feature[e.idx()];
    missed += curveEdge && uses[e.idx()] == 0;
    twice += uses[e.idx()] > 1 || (!curveEdge && uses[e.idx()] > 0);
    if (g.feature[e.idx()]) EXPECT_FALSE(g.boundary[e.idx()]);
  }
  EXPECT_EQ(missed, 0) << "curve edges in no curve";
  EXPECT_EQ(twice, 0) << "edges in more than one curve, or non-curve edges in a curve";
  for (auto v : mesh.vertices())
    if (g.corner[v.idx()]) EXPECT_TRUE(onCurveVertex[v.idx()]) << "a corner off every curve";
  int badKappa = 0;
  for (auto h : mesh.halfedges()) {
    const double k = g.curveKappa[h.idx()];
    const bool expected = onCurveHalfedge[h.idx()] && !mesh.is_boundary(h);
    badKappa += expected ? !std::isfinite(k) : !std::isnan(k);
  }
  EXPECT_EQ(badKappa, 0) << "curveKappa must be finite exactly on curve halfedges with a face";
}

}  // namespace test

namespace {

GeometryResult loadAndCompute(const std::string& path, const GeometryOptions& options = {}) {
  LoadMeshResult loaded = loadMeshFromFile(path);
  GeometryResult r;
  if (!loaded.status.ok()) {
    r.status = loaded.status;
    return r;
  }
  return computeGeometry(loaded.mesh, options);
}

TEST(FeatureCurves, CubeHasTwelveCurvesBetweenEightCorners) {
  const std::string path = test::examplesDir() + "/cube.obj";
  LoadMeshResult loaded = loadMeshFromFile(path);
  ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
  GeometryResult r = computeGeometry(loaded.mesh);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const Geometry& g = r.geometry;
  test::checkCurveStructure(loaded.mesh, g);
  ASSERT_EQ(g.curves.size(), 12u);
  int corners = 0, features = 0;
  for (bool c : g.corner) corners += c;
  for (bool f : g.feature) features += f;
  EXPECT_EQ(corners, 8);
  std::size_t curveEdges = 0;
  for (const FeatureCurve& c : g.curves) {
    EXPECT_FALSE(c.closed);
    EXPECT_FALSE(c.boundary);
    curveEdges += c.halfedges.size();
    for (int hi : c.halfedges) {
      auto h = loaded.mesh.halfedge_handle(hi);
      // Right angles, exactly representable geometry: rounding only.
      EXPECT_NEAR(g.dihedral[loaded.mesh.edge_handle(h).idx()], kPi / 2, 1e-12);
      // Straight edges: the face angles on either side of an edge point sum to π, so κ = 0.
      EXPECT_NEAR(g.curveKappa[hi], 0, 1e-12);
      EXPECT_NEAR(g.curveKappa[loaded.mesh.opposite_halfedge_handle(h).idx()], 0, 1e-12);
    }
  }
  EXPECT_EQ(static_cast<int>(curveEdges), features);
  // Each sharp edge of the cube (length 2) is one curve.
  for (const FeatureCurve& c : g.curves) {
    double length = 0;
    for (int hi : c.halfedges) length += g.length[loaded.mesh.edge_handle(loaded.mesh.halfedge_handle(hi)).idx()];
    EXPECT_NEAR(length, 2.0, 1e-12);
  }

  GeometryOptions noFeatures;
  noFeatures.detect_features = false;
  GeometryResult none = computeGeometry(loaded.mesh, noFeatures);
  ASSERT_TRUE(none.status.ok());
  EXPECT_TRUE(none.geometry.curves.empty());
  for (bool c : none.geometry.corner) EXPECT_FALSE(c);
}

TEST(FeatureCurves, FandiskHasFeatureCurves) {
  // fandisk.off lives in ../shared/meshes only; with the examples alone this checks the cube's
  // feature angle threshold instead (a 90° crease is found at 45° and not at 95°).
  const std::string shared = test::sharedMeshesDir();
  const std::string path = shared + "/fandisk.off";
  if (!shared.empty() && std::filesystem::exists(path)) {
    GeometryResult r = loadAndCompute(path);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    const Geometry& g = r.geometry;
    int features = 0, corners = 0, open = 0;
    for (bool f : g.feature) features += f;
    for (bool c : g.corner) corners += c;
    for (const auto& c : g.curves) open += !c.closed;
    std::printf("[fandisk] %d feature edges, %zu curves (%d open), %d corners\n", features, g.curves.size(), open,
                corners);
    EXPECT_GT(features, 100);
    EXPECT_GE(g.curves.size(), 10u);
    EXPECT_GT(corners, 0);
    for (auto e = 0u; e < g.feature.size(); ++e)
      if (g.feature[e]) EXPECT_GT(std::abs(g.dihedral[e]), 45 * kPi / 180);
  }
  GeometryOptions strict;
  strict.feature_angle_deg = 95;
  GeometryResult cube = loadAndCompute(test::examplesDir() + "/cube.obj", strict);
  ASSERT_TRUE(cube.status.ok());
  EXPECT_TRUE(cube.geometry.curves.empty());
}

// κ of a regular N-gon inscribed in a circle of radius R, at every vertex and so on every edge:
// exterior angle 2π/N over the chord 2R sin(π/N) = (1/R)(π/N)/sin(π/N) = (1/R)(1 + (π/N)²/6 + …).
double chordKappa(double R, int N) { return (2 * kPi / N) / (2 * R * std::sin(kPi / N)); }

TEST(FeatureCurves, FlatDiskBoundaryIsOneClosedCurveOfCurvatureOneOverR) {
  for (int N : {32, 64, 128}) {
    const double R = 1.7;
    Mesh mesh = test::flatDisk(R, 6, N);
    GeometryResult r = computeGeometry(mesh);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    const Geometry& g = r.geometry;
    test::checkCurveStructure(mesh, g);
    ASSERT_EQ(g.curves.size(), 1u);
    const FeatureCurve& c = g.curves[0];
    EXPECT_TRUE(c.closed);
    EXPECT_TRUE(c.boundary);
    EXPECT_EQ(static_cast<int>(c.halfedges.size()), N);
    // Discretization error of the chord polygon: (π/N)²/6 relative (plus rounding).
    const double chordError = (kPi / N) * (kPi / N) / 6;
    for (int hi : c.halfedges) {
      EXPECT_NEAR(g.curveKappa[hi], chordKappa(R, N), 1e-9 / R);
      EXPECT_NEAR(g.curveKappa[hi] * R, 1.0, 1.01 * chordError + 1e-9);
      EXPECT_TRUE(std::isnan(g.curveKappa[mesh.opposite_halfedge_handle(mesh.halfedge_handle(hi)).idx()]));
    }
  }
}

TEST(FeatureCurves, CapRimTurnsTowardTheCapAndIsGeodesicOnTheWall) {
  // Capped cylinder: the rim circles are sharp (90°). Seen from the flat cap the rim is a circle of
  // curvature 1/R (chord formula); seen from the wall it is a geodesic (the wall's faces are
  // rectangles: the angles on that side sum to π exactly), κ = 0.
  const double R = 0.8;
  const int N = 24;
  Mesh mesh = test::cappedCylinder(R, 2.0, N, 5);
  GeometryResult r = computeGeometry(mesh);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const Geometry& g = r.geometry;
  test::checkCurveStructure(mesh, g);
  ASSERT_EQ(g.curves.size(), 2u);
  for (const FeatureCurve& c : g.curves) {
    EXPECT_TRUE(c.closed);
    EXPECT_FALSE(c.boundary);
    EXPECT_EQ(static_cast<int>(c.halfedges.size()), N);
    for (int hi : c.halfedges) {
      for (auto h : {mesh.halfedge_handle(hi), mesh.opposite_halfedge_handle(mesh.halfedge_handle(hi))}) {
        const int f = mesh.face_handle(h).idx();
        const bool cap = std::abs(std::abs(g.normal[f].z()) - 1) < 1e-12;
        EXPECT_NEAR(g.curveKappa[h.idx()], cap ? chordKappa(R, N) : 0.0, 1e-9) << (cap ? "cap side" : "wall side");
      }
    }
  }
}

TEST(FeatureCurves, SquareBoundaryHasFourStraightCurves) {
  // Jittered interior, straight sides: 4 corners (90° turns), 4 open boundary curves with κ = 0.
  Mesh mesh = test::planarGrid(2, 1, 10, 6, 0.3);
  GeometryResult r = computeGeometry(mesh);
  ASSERT_TRUE(r.status.ok());
  const Geometry& g = r.geometry;
  test::checkCurveStructure(mesh, g);
  ASSERT_EQ(g.curves.size(), 4u);
  int corners = 0;
  for (bool c : g.corner) corners += c;
  EXPECT_EQ(corners, 4);
  for (const FeatureCurve& c : g.curves) {
    EXPECT_TRUE(c.boundary);
    EXPECT_FALSE(c.closed);
    EXPECT_TRUE(c.halfedges.size() == 10u || c.halfedges.size() == 6u);
    for (int hi : c.halfedges) EXPECT_NEAR(g.curveKappa[hi], 0, 1e-12);
  }
}

}  // namespace
}  // namespace mf

namespace mf {
namespace {

TEST(FeatureCurves, CreaseEndingOnTheBoundarySplitsTheBoundaryAtCorners) {
  // A rectangle [0,2]x[0,1] folded by 90° along x = 1: one straight feature curve from boundary to
  // boundary; its two ends meet 3 curve edges (corners), and the 4 rectangle corners turn by 90°:
  // 6 corners, 6 open boundary curves and 1 feature curve, every κ = 0 (straight lines in flat
  // pieces: rounding only).
  Mesh mesh = test::planarGrid(2, 1, 8, 5);
  for (auto v : mesh.vertices()) {
    auto q = mesh.point(v);
    if (q[0] > 1) mesh.set_point(v, Mesh::Point(1, q[1], q[0] - 1));
  }
  GeometryResult r = computeGeometry(mesh);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const Geometry& g = r.geometry;
  test::checkCurveStructure(mesh, g);
  int corners = 0, boundaryCurves = 0, featureCurves = 0;
  for (bool c : g.corner) corners += c;
  for (const FeatureCurve& c : g.curves) {
    (c.boundary ? boundaryCurves : featureCurves) += 1;
    EXPECT_FALSE(c.closed);
    for (int hi : c.halfedges) {
      auto h = mesh.halfedge_handle(hi);
      for (auto k : {h, mesh.opposite_halfedge_handle(h)})
        if (!mesh.is_boundary(k)) EXPECT_NEAR(g.curveKappa[k.idx()], 0, 1e-12);
    }
    if (!c.boundary) {
      EXPECT_EQ(c.halfedges.size(), 5u);
      EXPECT_NEAR(std::abs(g.dihedral[mesh.edge_handle(mesh.halfedge_handle(c.halfedges[0])).idx()]), kPi / 2, 1e-12);
    }
  }
  EXPECT_EQ(corners, 6);
  EXPECT_EQ(boundaryCurves, 6);
  EXPECT_EQ(featureCurves, 1);
}

}  // namespace
}  // namespace mf
