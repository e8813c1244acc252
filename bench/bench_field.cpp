// bench_field: the field solve of the pipeline (geometry + Euclidean cross field, or with --metric the
// curvature-aligned customized metric, its connection and the field in it), median of N runs per
// mesh, as JSON lines in the same shape as bench/wasm_bench.mjs prints, so scripts/bench.sh can put
// native and wasm side by side:
//   {"bench":"native","what":"solve_field","mesh":"igea.obj","faces":268686,"runs":5,"median_s":…,"min_s":…,"max_s":…,
//    "timings_s":{…}}
//   bench_field [--runs N] [--metric] MESH...
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/common/keep_freed_memory.h"
#include "core/common/timer.h"
#include "core/mesh/load_mesh.h"
#include "core/pipeline/run_pipeline.h"

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  int runs = 5;
  bool metric = false;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--metric")) metric = true;
    else if (argv[i][0] == '-') { std::fprintf(stderr, "usage: bench_field [--runs N] [--metric] MESH...\n"); return 2; }
    else meshes.push_back(argv[i]);
  }
  if (meshes.empty()) { std::fprintf(stderr, "usage: bench_field [--runs N] [--metric] MESH...\n"); return 2; }
  int failures = 0;
  for (const std::string& path : meshes) {
    std::string name = path.substr(path.find_last_of('/') + 1);
    mf::LoadMeshResult loaded = mf::loadMeshFromFile(path);
    if (!loaded.status.ok()) {
      std::printf("{\"bench\":\"native\",\"mesh\":\"%s\",\"error\":\"%s\"}\n", name.c_str(), loaded.status.message.c_str());
      ++failures;
      continue;
    }
    mf::Design design;
    design.autos.curvature = metric;
    mf::PipelineOptions options;
    options.metric = metric;
    std::vector<double> seconds;
    nlohmann::json timings;
    for (int r = 0; r < runs; ++r) {
      mf::Timer t;
      mf::PipelineResult result = mf::runPipeline(loaded.mesh, design, options);
      seconds.push_back(t.seconds());
      if (!result.status.ok()) {
        std::printf("{\"bench\":\"native\",\"mesh\":\"%s\",\"error\":\"%s\"}\n", name.c_str(), result.status.message.c_str());
        ++failures;
        break;
      }
      timings = result.report["timings_s"];
    }
    if (static_cast<int>(seconds.size()) != runs) continue;
    std::sort(seconds.begin(), seconds.end());
    double median = runs % 2 ? seconds[runs / 2] : 0.5 * (seconds[runs / 2 - 1] + seconds[runs / 2]);
    std::printf("{\"bench\":\"native\",\"what\":\"%s\",\"mesh\":\"%s\",\"faces\":%zu,\"runs\":%d,\"median_s\":%.6f,"
                "\"min_s\":%.6f,\"max_s\":%.6f,\"timings_s\":%s}\n",
                metric ? "solve_metric" : "solve_field", name.c_str(), loaded.mesh.n_faces(), runs, median, seconds.front(),
                seconds.back(), timings.dump().c_str());
    std::fflush(stdout);
  }
  return failures ? 1 : 0;
}
