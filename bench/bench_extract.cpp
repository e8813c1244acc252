// bench_extract: quad extraction alone (extractQuads, with its repair) on the map runPipeline gives a
// mesh (the --auto design, default density), with and without step 0 (snapping the map to its
// integers, extract_quads.h), interleaved, so the two are timed side by side in one run on the same
// map. One JSON line per mesh and variant:
//   {"bench":"native","what":"extract","mesh":…,"variant":"snap"|"no_snap","runs":N,"cpu_s":median,
//    "wall_s":median,"grid_points":…,"quads":…,"repairs":…,"repaired_quads":…,"problems":…}
//   bench_extract [--auto curvature,features,boundary] [--runs N] MESH...
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench_quads_common.h"
#include "core/common/keep_freed_memory.h"
#include "core/common/timer.h"
#include "core/mesh/load_mesh.h"
#include "core/pipeline/run_pipeline.h"

namespace {

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  mf::keepFreedMemory();
  std::string autos = "curvature,features,boundary";
  int runs = 5;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--auto") && i + 1 < argc) autos = argv[++i];
    else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: bench_extract [--auto curvature,features,boundary] [--runs N] MESH...\n");
      return 2;
    } else meshes.push_back(argv[i]);
  }
  for (const std::string& path : meshes) {
    auto loaded = mf::loadMeshFromFile(path);
    if (!loaded.status.ok()) {
      mf::bench::printBenchError("extract", path, "", loaded.status.message);
      continue;
    }
    mf::PipelineOptions po;
    po.quads = true;
    mf::PipelineResult r = mf::runPipeline(loaded.mesh, mf::bench::designFromAutos(autos), po);
    if (!r.status.ok()) {
      mf::bench::printBenchError("extract", path, "", r.status.message);
      continue;
    }
    // The mesh the map lives on (refined for the parameterization, or the input) and its geometry.
    std::shared_ptr<const mf::Mesh> mesh = r.quads.refinedMesh ? r.quads.refinedMesh : std::make_shared<mf::Mesh>(loaded.mesh);
    mf::Geometry geometry = r.geometry;
    mf::SeamlessMap map = r.quads.map;
    if (r.quads.refinedMesh) {
      geometry = mf::computeGeometry(*mesh).geometry;
      map.flippedFaces.clear();  // renamed to input faces by mapQuadsToInput; the extraction finds them itself
    }
    const char* names[2] = {"snap", "no_snap"};
    std::vector<double> cpu[2], wall[2];
    mf::QuadExtractionResult last[2];
    for (int run = 0; run < runs; ++run)
      for (int v = 0; v < 2; ++v) {
        mf::ExtractQuadsOptions eo;
        eo.snap_to_integers = v == 0;
        const double c0 = cpuSeconds();
        mf::Timer timer;
        last[v] = mf::extractQuads(*mesh, geometry, map, eo);
        wall[v].push_back(timer.seconds());
        cpu[v].push_back(cpuSeconds() - c0);
      }
    for (int v = 0; v < 2; ++v) {
      std::size_t filled = 0;
      for (const auto& p : last[v].repairs) filled += p.quadsFilled;
      std::printf("{\"bench\":\"native\",\"what\":\"extract\",\"mesh\":\"%s\",\"variant\":\"%s\",\"runs\":%d,\"cpu_s\":%.4f,"
                  "\"wall_s\":%.4f,\"grid_points\":%zu,\"quads\":%zu,\"repairs\":%zu,\"repaired_quads\":%zu,\"problems\":%zu}\n",
                  path.c_str(), names[v], runs, median(cpu[v]), median(wall[v]), last[v].gridPoints,
                  last[v].quads.quads.size(), last[v].repairs.size(), filled, last[v].problems.size());
      std::fflush(stdout);
    }
  }
  return 0;
}
