// Extraction depends continuously on the map: the integer-grid map runPipeline produces (the issue's
// design, --auto curvature,features,boundary, default density), moved by random offsets of 1e-9 to
// 1e-7 of a grid cell (the same point in every chart: quads/map_perturbation.h), gives the same
// grid — grid points, traced edges, quads and their connectivity, the map's problems — and, after the
// repair, the same quad mesh. The maps' own rounding is of that order (parameterize.h: cond · ε · |uv|),
// so a result that changed under it would be an accident of the solve's last bits.
//
// Known limit, measured here: hele_shaw's repaired output still changes (its raw grid does not). Its
// repair patches are chosen among exact ties (a flat, regular grid: corners of exactly 180°, chords
// that score alike), ordered by the positions' last bits (repair_quad_holes.cpp's chord ranking);
// at 1e-9 one of six moves left a 224-face hole open instead of filling it. Ordering those ties by
// index instead moved the pipeline's own hele_shaw result from clean at 4,311 quads to a hole left
// open after 3 retries (and fandisk from 5,211 quads, Hausdorff 0.0068, to 2,563, 0.0297), so it did
// not land; the repair's fill needs its own tie-stable choice first.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/pipeline/run_pipeline.h"
#include "pipeline/pipeline_test_meshes.h"
#include "quads/map_perturbation.h"
#include "test_meshes.h"

namespace mf {
namespace {

struct MapCase {
  std::string name;
  std::shared_ptr<const Mesh> mesh;  // the mesh the map lives on (refined for the parameterization, or the input)
  Geometry geometry;
  SeamlessMap map;
};

// runPipeline's map of `mesh` with the design.
bool pipelineMap(const std::string& name, const Mesh& mesh, MapCase& out) {
  Design d;
  d.autos.curvature = d.autos.features = d.autos.boundary = true;
  PipelineOptions o;
  o.quads = true;
  PipelineResult r = runPipeline(mesh, d, o);
  EXPECT_TRUE(r.status.ok()) << name << ": " << r.status.message;
  if (!r.status.ok()) return false;
  out.name = name;
  out.map = r.quads.map;
  if (r.quads.refinedMesh) {
    out.mesh = r.quads.refinedMesh;
    auto geo = computeGeometry(*out.mesh);
    EXPECT_TRUE(geo.status.ok());
    out.geometry = std::move(geo.geometry);
    // mapQuadsToInput renamed the folded faces to their input faces; the extraction finds the
    // folded ones (det ≤ 0) itself, for the map and its perturbations alike.
    out.map.flippedFaces.clear();
    out.name += " (refined)";
  } else {
    out.mesh = std::make_shared<Mesh>(mesh);
    out.geometry = r.geometry;
  }
  return true;
}

// How many of the moved maps gave a different extraction (each size, two seeds); prints each change.
int changedExtractions(const MapCase& c, bool repair) {
  int changed = 0;
  const double tol = 1e-6 * c.geometry.bboxDiagonal;
  ExtractQuadsOptions eo;
  eo.repair = repair;
  const QuadExtractionResult base = extractQuads(*c.mesh, c.geometry, c.map, eo);
  EXPECT_TRUE(base.status.ok()) << base.status.message;
  for (double size : {1e-9, 1e-8, 1e-7})
    for (unsigned seed = 1; seed <= 2; ++seed) {
      int kept = 0;
      const SeamlessMap moved = test::perturbMap(*c.mesh, c.map, size, seed, &kept);
      const QuadExtractionResult r = extractQuads(*c.mesh, c.geometry, moved, eo);
      EXPECT_TRUE(r.status.ok()) << r.status.message;
      const test::ExtractionDifference d = test::compareExtractions(base, r, tol);
      if (test::identical(d)) continue;
      ++changed;
      std::printf("[stability] %s %s, offset %.0e seed %u (%d singular vertices kept): %s\n", c.name.c_str(),
                  repair ? "repaired" : "raw grid", size, seed, kept, d.summary.c_str());
    }
  std::printf("[stability] %s %s: %zu grid points, %zu quads, %zu repairs, map problems %s; %d of 6 moved maps differ\n",
              c.name.c_str(), repair ? "repaired" : "raw grid", base.gridPoints, base.quads.quads.size(),
              base.repairs.size(), test::problemCounts(repair ? base.mapProblems : base.problems).c_str(), changed);
  return changed;
}

TEST(ExtractionStability, PerturbingThePipelinesMapFarBelowACellKeepsTheQuads) {
  std::vector<std::pair<std::string, std::string>> meshes = {{"spot", test::examplesDir() + "/spot.obj"},
                                                             {"bob_small", test::examplesDir() + "/bob_small.obj"}};
  if (test::hasSharedMeshes())
    for (const char* n : {"hele_shaw.obj", "fandisk.off", "camelhead.off", "bunny.off", "plate_holes.obj",
                          "flat_plate_holes.off"})
      meshes.push_back({n, test::sharedMeshesDir() + "/" + n});
  for (const auto& [name, path] : meshes) {
    SCOPED_TRACE(name);
    auto loaded = loadMeshFromFile(path);
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    MapCase c;
    if (!pipelineMap(name, loaded.mesh, c)) continue;
    EXPECT_EQ(changedExtractions(c, false), 0);
    const int repairedChanges = changedExtractions(c, true);
    if (name != "hele_shaw.obj") EXPECT_EQ(repairedChanges, 0);  // hele_shaw: the known limit above
  }
}

}  // namespace
}  // namespace mf
