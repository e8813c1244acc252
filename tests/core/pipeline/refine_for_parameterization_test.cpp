// Refinement for the parameterization (core/quads/refine_for_parameterization.h) in the pipeline: a
// flat square made of a fan of slivers (a few triangles many grid cells long with tiny angles, as a
// CAD export's plate) gives the exact grid, a disk made so gives the field-aligned grid refined;
// refinement keeps the singularities; a mesh whose edges are short against the cell goes through
// unrefined.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/field/connection.h"
#include "core/pipeline/run_pipeline.h"
#include "core/quads/cut_graph.h"
#include "core/quads/refine_for_parameterization.h"
#include "core/mesh/load_mesh.h"
#include "mesh_builders.h"
#include "test_meshes.h"

namespace mf {
namespace {

// The square [0,10]² as a fan from its centre to n points on each side: 4n slivers 5–7 long with an
// angle of ~360°/4n at the centre (n = 40: 2.25°).
Mesh sliverFanSquare(int n) {
  std::vector<Vec3> p{Vec3(5, 5, 0)};
  for (int i = 0; i < n; ++i) p.emplace_back(10.0 * i / n, 0, 0);        // bottom, left to right
  for (int i = 0; i < n; ++i) p.emplace_back(10, 10.0 * i / n, 0);       // right, bottom to top
  for (int i = 0; i < n; ++i) p.emplace_back(10 - 10.0 * i / n, 10, 0);  // top, right to left
  for (int i = 0; i < n; ++i) p.emplace_back(0, 10 - 10.0 * i / n, 0);   // left, top to bottom
  std::vector<std::array<int, 3>> f;
  const int m = 4 * n;
  for (int k = 0; k < m; ++k) f.push_back({0, 1 + k, 1 + (k + 1) % m});
  return test::makeMesh(p, f);
}

TEST(RefineForParameterization, SliverFanGivesTheGrid) {
  const Mesh mesh = sliverFanSquare(40);
  Design d;
  d.autos.boundary = true;
  d.params.target_quads = 400;  // h = 0.5: the slivers are 10–14 cells long
  PipelineOptions o;
  o.quads = true;
  const PipelineResult r = runPipeline(mesh, d, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& q = r.report["quads"];
  EXPECT_TRUE(q["pure_quad"].get<bool>());
  EXPECT_TRUE(r.quads.problems.empty());
  // The exact grid at the density asked: a 10 × 10 square at h = 0.5, 400 squares. The field is
  // constant, so the map is uv = x / h on the slivers as on any triangulation, with every fan vertex
  // on an iso-line and half of them on grid points. Before extraction snapped the map to its integers
  // (extract_quads.cpp), traces through those vertices failed on the solve's rounding: the input's
  // grid was clean only after two density retries (1,600 quads), and the refined mesh's was taken
  // (400 quads, one repair patch of 94 at the centre).
  EXPECT_EQ(r.quads.quality.count, 400u) << q.dump();
  EXPECT_EQ(q["density_retries"].get<int>(), 0) << q.dump();
  EXPECT_EQ(r.quads.quality.repairedQuads, 0u) << q.dump();
  EXPECT_GT(r.quads.quality.minScaledJacobian, 1 - 1e-6);
  for (int v : r.quads.quads.sourceFace) EXPECT_LT(v, static_cast<int>(mesh.n_faces()));
}

// A disk [radius 5] as a fan of 40 slivers from its centre: the boundary-aligned field turns around
// the centre, so the map must bend inside the slivers (9° at the centre, 5 long against a cell of
// ~0.4): the input's own map needs the refinement (measured: refined, 218 quads, 4 repair patches of
// 25 quads, min scaled Jacobian 0.074).
Mesh sliverFanDisk(int m) {
  std::vector<Vec3> p{Vec3(0, 0, 0)};
  for (int i = 0; i < m; ++i) p.emplace_back(5 * std::cos(2 * kPi * i / m), 5 * std::sin(2 * kPi * i / m), 0);
  std::vector<std::array<int, 3>> f;
  for (int k = 0; k < m; ++k) f.push_back({0, 1 + k, 1 + (k + 1) % m});
  return test::makeMesh(p, f);
}

// Refinement is a fallback: a fan of 24 slivers (15° at the centre) at the same density is clean on
// the input mesh at once, and refined it needed 3 retries and 458 repaired quads (measured), so the
// input's result stays.
TEST(RefineForParameterization, ACleanResultOnTheInputIsKept) {
  const Mesh mesh = sliverFanSquare(6);
  Design d;
  d.autos.boundary = true;
  d.params.target_quads = 400;
  PipelineOptions o;
  o.quads = true;
  const PipelineResult r = runPipeline(mesh, d, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& q = r.report["quads"];
  EXPECT_EQ(q["refined_faces"].get<int>(), 0) << q.dump();
  EXPECT_EQ(q["density_retries"].get<int>(), 0) << q.dump();
  EXPECT_TRUE(r.quads.problems.empty());
  EXPECT_FALSE(r.quads.refinedMesh);
  EXPECT_EQ(r.quads.map.uv.size(), mesh.n_faces());
}

// The command on plate_holes (extended suite): a CAD plate whose top and bottom are fans of
// slivers (min angle 0.024°, edges up to 254 against a default cell of 23) and whose walls are 12.7
// thick. Before: 20 grid quads extracted, the whole mesh remeshed triangle by triangle (3,756 quads).
// Now: refined, the field solved again there, the cell set by the walls; measured 989 quads, two
// repairs of 104 quads, min scaled Jacobian 0.026, Hausdorff 0.017. But those two patches were
// disks over two of the plate's five tunnels (bolt holes about a cell wide: the removed quads ring
// the tunnels on both faces), so the quads had genus 3, the input 5 (quadTopologyProblems said so).
// Now the repair sees that disks would change the topology (repair_quad_holes.h, 3b): the region
// under one loop of 76 edges holds a handle (χ −1: the input's −8 less the kept quads' −7), neither
// a disk nor a cylinder, so the hole is left open and named (969 quads), never closed. Known limit,
// asserted as such: the only problem is that open hole, with its faces and why; the topology is not
// silently changed. Without ../shared/meshes the sliver disk stands in and must be clean.
TEST(RefineForParameterization, PlateHolesGivesTheGrid) {
  Mesh mesh;
  Design d;
  std::string name = "sliver disk";
  if (test::hasSharedMeshes()) {
    auto loaded = loadMeshFromFile(test::sharedMeshesDir() + "/plate_holes.obj");
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    mesh = loaded.mesh;
    name = "plate_holes";
    d.autos.curvature = d.autos.features = true;
  } else {
    mesh = sliverFanDisk(40);
    d.params.target_quads = 400;
  }
  SCOPED_TRACE(name);
  d.autos.boundary = true;
  PipelineOptions o;
  o.quads = true;
  const PipelineResult r = runPipeline(mesh, d, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& q = r.report["quads"];
  EXPECT_GT(q["refined_faces"].get<int>(), 0);
  EXPECT_TRUE(q["manifold"].get<bool>());
  if (name == "plate_holes" && !q["problems"].empty()) {
    for (const auto& p : q["problems"]) {
      EXPECT_EQ(p["kind"].get<std::string>(), "repair_failed") << p["message"].get<std::string>();
      EXPECT_NE(p["message"].get<std::string>().find("a disk patch would change the surface's topology"), std::string::npos)
          << p["message"].get<std::string>();
      EXPECT_FALSE(p["faces"].empty());
    }
    EXPECT_FALSE(q["pure_quad"].get<bool>());  // said so: not called clean
  } else {
    EXPECT_TRUE(q["pure_quad"].get<bool>());
    EXPECT_TRUE(q["problems"].empty()) << q["problems"].dump();
  }
  for (const auto& p : q["repairs"])
    EXPECT_NE(p["kind"].get<std::string>(), "remeshed_component") << p["message"].get<std::string>();
  EXPECT_LT(q["repaired_quads"].get<double>(), 0.25 * q["count"].get<double>());
}

TEST(RefineForParameterization, KeepsSingularitiesAndFrames) {
  // A field with singularities (icosphere: index sum 2, 8+ cones), refined to a third of its edges.
  const Mesh mesh = test::icosphere(1.0, 2);
  GeometryOptions go;
  go.curvature_tensor = false;
  const GeometryResult g = computeGeometry(mesh, go);
  ASSERT_TRUE(g.status.ok());
  const FieldResult fr = solveField(mesh, g.geometry, euclideanConnection(g.geometry), {}, FieldOptions{});
  ASSERT_TRUE(fr.status.ok());
  const CutGraphResult c0 = computeCutGraph(mesh, g.geometry, fr.field);
  ASSERT_TRUE(c0.status.ok());
  const RefinedForParameterization rf =
      refineForParameterization(mesh, g.geometry, fr.field, longestEdge(mesh, g.geometry, fr.field) / 3, go);
  ASSERT_TRUE(rf.status.ok()) << rf.status.message;
  EXPECT_EQ(rf.refinedFaces, static_cast<int>(mesh.n_faces()));
  EXPECT_GT(rf.mesh.n_faces(), 4 * mesh.n_faces());
  EXPECT_LE(longestEdge(rf.mesh, rf.geometry, rf.field), longestEdge(mesh, g.geometry, fr.field) / 3 * (1 + 1e-12));
  const CutGraphResult c1 = computeCutGraph(rf.mesh, rf.geometry, rf.field);
  ASSERT_TRUE(c1.status.ok());
  int sum0 = 0, sum1 = 0, n0 = 0;
  for (int v = 0; v < static_cast<int>(mesh.n_vertices()); ++v) {
    EXPECT_EQ(c1.cut.singularity[v], c0.cut.singularity[v]) << "vertex " << v;
    sum0 += c0.cut.singularity[v];
    n0 += c0.cut.singularity[v] != 0;
  }
  for (int v = 0; v < static_cast<int>(rf.mesh.n_vertices()); ++v) {
    sum1 += c1.cut.singularity[v];
    if (v >= static_cast<int>(mesh.n_vertices())) EXPECT_EQ(c1.cut.singularity[v], 0) << "new vertex " << v;
  }
  EXPECT_GT(n0, 0);
  EXPECT_EQ(sum1, sum0);
  // Children carry their parent's frame vectors (the same 3D tangent vectors).
  for (int t = 0; t < static_cast<int>(rf.mesh.n_faces()); ++t) {
    const int p = rf.parent[t];
    for (int k = 0; k < 2; ++k) {
      const Vec3 wp = fr.field.frame[p][k].x() * g.geometry.e1[p] + fr.field.frame[p][k].y() * g.geometry.e2[p];
      const Vec3 wc = rf.field.frame[t][k].x() * rf.geometry.e1[t] + rf.field.frame[t][k].y() * rf.geometry.e2[t];
      EXPECT_LT((wp - wc).norm(), 1e-9 * wp.norm());
    }
  }
}

TEST(RefineForParameterization, ShortEdgesGoThroughUnrefined) {
  const Mesh mesh = test::planarGrid(10, 10, 20, 20);  // edges 0.5–0.7 against h = 1
  Design d;
  d.autos.boundary = true;
  d.params.target_quads = 100;
  PipelineOptions o;
  o.quads = true;
  const PipelineResult r = runPipeline(mesh, d, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.report["quads"]["refined_faces"].get<int>(), 0);
  EXPECT_FALSE(r.quads.refinedMesh);
  EXPECT_EQ(r.quads.map.uv.size(), mesh.n_faces());
}

}  // namespace
}  // namespace mf
