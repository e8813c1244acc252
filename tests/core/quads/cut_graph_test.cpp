// Cut graph helpers (core/quads/cut_graph.h): singularity indices from the matchings, and the
// cancellation of opposite singularity pairs closer than a grid cell, which parameterize() applies
// before rounding (rounding would put both on integer points: one point collapses the faces between
// them, two points a cell apart tear a neighbourhood smaller than a cell).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "core/field/connection.h"
#include "core/field/solve_field.h"
#include "core/mesh/load_mesh.h"
#include "test_meshes.h"

#include "core/geometry/geometry.h"
#include "core/quads/cut_graph.h"
#include "core/quads/parameterize.h"
#include "quad_test_fields.h"

namespace mf {
namespace {

// The axis field's cut graph on the grid, with a ±1/4 pair planted on vertices (i, j) and
// (i + L, j): a quarter-turn matching on each edge of the row between them (cut edges now). An edge
// is crossed in opposite senses around its two ends (CutGraph::singularity's sum), so r_e = σ
// changes the sum at its ends by ±1; with σ = +1 when face(q→p) is f0 for the edge walked p → q,
// consecutive edges cancel at the inner vertices and only the two ends become singular.
struct PlantedPair {
  Mesh mesh;
  Geometry geometry;
  CutGraph cut;
  int a = -1, b = -1;  // the edge's ends
};

PlantedPair plantPair(int n, double size, int i, int j, int L = 1) {
  PlantedPair p;
  p.mesh = test::flatGrid(n, size);
  auto geo = computeGeometry(p.mesh);
  EXPECT_TRUE(geo.status.ok());
  p.geometry = geo.geometry;
  auto cut = computeCutGraph(p.mesh, p.geometry, test::axisAlignedField(p.mesh, p.geometry));
  EXPECT_TRUE(cut.status.ok());
  p.cut = cut.cut;
  p.a = j * (n + 1) + i;
  p.b = p.a + L;
  for (int from = p.a; from < p.b; ++from)
    for (auto oh : p.mesh.voh_range(Mesh::VertexHandle(from)))
      if (p.mesh.to_vertex_handle(oh).idx() == from + 1) {
        int e = p.mesh.edge_handle(oh).idx();
        int f0 = p.mesh.face_handle(p.mesh.halfedge_handle(Mesh::EdgeHandle(e), 0)).idx();
        int sigma = p.mesh.face_handle(p.mesh.opposite_halfedge_handle(oh)).idx() == f0 ? 1 : -1;
        p.cut.rotation[e] = (sigma + 4) % 4;
        p.cut.cut[e] = true;
      }
  p.cut.singularity = singularityIndices(p.mesh, p.cut.rotation);
  return p;
}

TEST(CutGraph, AQuarterTurnOnOneEdgePlantsAnOppositePair) {
  // The planar axis field has no singularity; one edge with r = 1 is crossed in opposite senses
  // around its two ends, so exactly those two get indices +1 and −1 (in quarter turns).
  PlantedPair p = plantPair(12, 3.0, 6, 6);
  int plus = 0, minus = 0, other = 0;
  for (auto vh : p.mesh.vertices()) {
    int s = p.cut.singularity[vh.idx()];
    if (s == 0) continue;
    bool end = vh.idx() == p.a || vh.idx() == p.b;
    if (end && s == 1) ++plus;
    else if (end && s == -1) ++minus;
    else ++other;
  }
  EXPECT_EQ(plus, 1);
  EXPECT_EQ(minus, 1);
  EXPECT_EQ(other, 0);
}

TEST(CutGraph, CancelsOppositePairsCloserThanTheLimitOnly) {
  PlantedPair p = plantPair(12, 3.0, 6, 6);
  EdgeData<double> unit(p.mesh.n_edges(), 1.0);  // every edge one "cell" long
  // The pair is one edge apart: a limit of 0.5 keeps it, 1.5 cancels it.
  auto kept = cancelSingularityPairs(p.mesh, p.geometry, p.cut, unit, 0.5);
  ASSERT_TRUE(kept.status.ok()) << kept.status.message;
  EXPECT_EQ(kept.cancelledPairs, 0);
  EXPECT_EQ(kept.cut.singularity[p.a] * kept.cut.singularity[p.b], -1);
  auto gone = cancelSingularityPairs(p.mesh, p.geometry, p.cut, unit, 1.5);
  ASSERT_TRUE(gone.status.ok()) << gone.status.message;
  EXPECT_EQ(gone.cancelledPairs, 1);
  for (auto vh : p.mesh.vertices()) EXPECT_EQ(gone.cut.singularity[vh.idx()], 0) << "vertex " << vh.idx();
  // The indices are recomputed from the changed matchings, not just overwritten.
  EXPECT_EQ(singularityIndices(p.mesh, gone.cut.rotation), gone.cut.singularity);
  // Every edge with a non-zero matching is a cut edge (the parameterization's seams).
  for (auto eh : p.mesh.edges())
    if (gone.cut.rotation[eh.idx()] != 0) EXPECT_TRUE(gone.cut.cut[eh.idx()]) << "edge " << eh.idx();
}

TEST(CutGraph, CancelsAPairSeveralEdgesApartAlongAPath) {
  // A pair three edges apart: the cancellation's path runs through two regular vertices, whose
  // indices it must leave at 0, and a limit below the path length keeps the pair.
  PlantedPair p = plantPair(14, 3.5, 4, 7, 3);
  p.cut.singularity = singularityIndices(p.mesh, p.cut.rotation);
  int singular = 0;
  for (int s : p.cut.singularity) singular += s != 0;
  ASSERT_EQ(singular, 2);  // the ends of the 3-edge segment
  EdgeData<double> unit(p.mesh.n_edges(), 1.0);
  EXPECT_EQ(cancelSingularityPairs(p.mesh, p.geometry, p.cut, unit, 2.5).cancelledPairs, 0);
  auto gone = cancelSingularityPairs(p.mesh, p.geometry, p.cut, unit, 3.5);
  ASSERT_TRUE(gone.status.ok()) << gone.status.message;
  EXPECT_EQ(gone.cancelledPairs, 1);
  for (int s : gone.cut.singularity) EXPECT_EQ(s, 0);
}

TEST(Parameterize, CancelledPairGivesTheExactGridAndAKeptPairDoesNot) {
  // A 12×12 grid over [0,3]² with the axis field and a planted pair one edge (a quarter cell at
  // 16 quads... here h = 0.75: 16 cells, edges 0.25 long = 1/3 cell) apart. Cancelled, the
  // matchings are those of the constant field again: the continuous minimizer is uv = x/h exactly,
  // so Eq. 9 vanishes (up to the solve's rounding, far below 1e-12 of the area) and nothing folds.
  // Kept, both ends must sit on integer points a third of a cell apart: the map cannot be the grid
  // (its energy is bounded away from 0) — the case the cancellation exists for.
  PlantedPair p = plantPair(12, 3.0, 6, 6);
  ParameterizeOptions on, off;
  on.quad_size = off.quad_size = 0.75;
  off.cancel_pairs_within = 0;
  auto a = parameterize(p.mesh, p.geometry, p.cut, on);
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  EXPECT_EQ(a.cancelledSingularityPairs, 1);
  EXPECT_TRUE(a.map.flippedFaces.empty()) << a.map.flippedFaces.size() << " folds";
  EXPECT_LT(a.energy, 1e-12);
  EXPECT_EQ(a.unroundable, 0);
  for (int s : a.singularity) EXPECT_EQ(s, 0);
  auto b = parameterize(p.mesh, p.geometry, p.cut, off);
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  EXPECT_EQ(b.cancelledSingularityPairs, 0);
  EXPECT_EQ(b.singularity[p.a] * b.singularity[p.b], -1);
  EXPECT_GT(b.energy, 1e-3);
  std::printf("[cut_graph] planted pair: cancelled energy %.3g, %zu folds; kept energy %.3g, %zu folds\n", a.energy,
              a.map.flippedFaces.size(), b.energy, b.map.flippedFaces.size());
}

// Regression (Fig. 8 design on fandisk): the cut graph reads the field's own period jumps. A field
// solved in a connection that turns away from R̄ (as a customized metric's does: up to 28° on one
// edge at the border of a scale region) with bases far from orthonormal has frames whose Euclidean
// best fit picks another quarter turn on some edges (18, 674 and 14 on cube, spot and bob_small
// here). computeCutGraph keeps whichever reading has fewer singular vertices: so its count is at
// most the field's, and equal to the field's indices vertex by vertex when it took the field's.
// (The old code matched by the Euclidean fit only, and differed from the field at those edges.)
TEST(CutGraph, ReadsTheFieldsPeriodJumpsWhenTheyGiveFewerSingularities) {
  int meshes = 0;
  for (const std::string& path : test::testMeshes(test::MeshSet::Small)) {
    auto loaded = loadMeshFromFile(path);
    ASSERT_TRUE(loaded.status.ok()) << path;
    if (loaded.mesh.n_faces() > 8000) continue;  // keep the suite fast
    SCOPED_TRACE(path);
    auto geo = computeGeometry(loaded.mesh);
    ASSERT_TRUE(geo.status.ok());
    // A metric-like connection: SPD bases of anisotropy up to e^1.2 at random orientations, and
    // angles turned by up to ±0.5 rad per edge.
    Connection c = euclideanConnection(geo.geometry);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (auto& G : c.toBasis) {
      const Mat2 R = rotation(3 * u(rng));
      G = R * Eigen::Vector2d(std::exp(0.6 * u(rng)), std::exp(0.6 * u(rng))).asDiagonal() * R.transpose();
    }
    for (int e = 0; e < static_cast<int>(loaded.mesh.n_edges()); ++e)
      if (!loaded.mesh.is_boundary(loaded.mesh.edge_handle(e))) c.angle[e] += 0.5 * u(rng);
    FieldResult field = solveField(loaded.mesh, geo.geometry, c, {}, FieldOptions{});
    ASSERT_TRUE(field.status.ok()) << field.status.message;
    CutGraphResult cut = computeCutGraph(loaded.mesh, geo.geometry, field.field);
    ASSERT_TRUE(cut.status.ok()) << cut.status.message;
    int differ = 0, cutSingular = 0, fieldSingular = 0;
    for (auto vh : loaded.mesh.vertices()) {
      if (loaded.mesh.is_boundary(vh)) continue;
      const int i = ((field.field.index[vh.idx()] % 4) + 4) % 4;
      differ += cut.cut.singularity[vh.idx()] != (i == 3 ? -1 : i);
      cutSingular += cut.cut.singularity[vh.idx()] != 0;
      fieldSingular += i != 0;
    }
    EXPECT_LE(cutSingular, fieldSingular);
    // Without the field's jumps (the old reading) the cut graph differs from the field's indices.
    FrameField euclidean = field.field;
    euclidean.matching.clear();
    CutGraphResult fit = computeCutGraph(loaded.mesh, geo.geometry, euclidean);
    ASSERT_TRUE(fit.status.ok());
    int fitSingular = 0;
    for (int s : fit.cut.singularity) fitSingular += s != 0;
    EXPECT_LE(cutSingular, fitSingular);
    if (cutSingular == fieldSingular && fieldSingular < fitSingular) EXPECT_EQ(differ, 0);
    std::printf("%s: singular vertices field %d, Euclidean fit %d, cut graph %d (%d differ from the field)\n",
                path.c_str(), fieldSingular, fitSingular, cutSingular, differ);
    ++meshes;
  }
  EXPECT_GT(meshes, 0);
}

}  // namespace
}  // namespace mf
