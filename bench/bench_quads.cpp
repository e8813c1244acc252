// bench_quads: the full pipeline with quadrangulation (metric + field + seamless map + extraction)
// at a given quad density, median of N runs per mesh and density, with the quality of the last run,
// as JSON lines in the shape bench/bench_field.cpp prints:
//   {"bench":"native","what":"quads","mesh":"fandisk.off","faces":14454,"target_quads":5000,"runs":1,
//    "median_s":…,"min_s":…,"max_s":…,"timings_s":{…},"quads":{count, pure_quad, manifold, closed, …}}
//   bench_quads [--runs N] [--targets 5000,20000] [--auto curvature,features,boundary] [--no-metric] MESH...
// Default: 1 run, targets 5000 and 20000, --auto features,boundary,curvature (the design).
// A target of 0 ("--targets 0") leaves the density to the pipeline's default (#faces / 5, as the CLI).
// --no-metric: Euclidean field (g = ḡ) aligned to features and boundaries, no metric stage.
// "quads" also holds the parameterization's diagnostics (singularities, integer conditions, solves,
// folds before rounding, worst integer residual).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/keep_freed_memory.h"
#include "core/common/timer.h"
#include "core/mesh/load_mesh.h"
#include "bench_quads_common.h"
#include "core/pipeline/run_pipeline.h"

namespace {

int usage() {
  std::fprintf(stderr, "usage: bench_quads [--runs N] [--targets N,N,...] [--auto curvature,features,boundary|none] [--no-metric] MESH...\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  int runs = 1;
  std::vector<long> targets{5000, 20000};
  std::string autos = "curvature,features,boundary";
  std::vector<std::string> meshes;
  bool metric = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--targets") && i + 1 < argc) {
      targets.clear();
      std::stringstream list(argv[++i]);
      std::string item;
      while (std::getline(list, item, ',')) targets.push_back(std::max(0L, std::atol(item.c_str())));
    } else if (!std::strcmp(argv[i], "--auto") && i + 1 < argc) {
      autos = argv[++i];
    } else if (!std::strcmp(argv[i], "--no-metric")) {
      metric = false;
    } else if (argv[i][0] == '-') {
      return usage();
    } else {
      meshes.push_back(argv[i]);
    }
  }
  if (meshes.empty() || targets.empty()) return usage();
  int failures = 0;
  for (const std::string& path : meshes) {
    std::string name = path.substr(path.find_last_of('/') + 1);
    mf::LoadMeshResult loaded = mf::loadMeshFromFile(path);
    if (!loaded.status.ok()) {
      mf::bench::printBenchError("quads", name, "", loaded.status.message);
      ++failures;
      continue;
    }
    mf::Design design = mf::bench::designFromAutos(autos);
    mf::PipelineOptions options;
    options.quads = true;
    options.metric = metric;
    for (long target : targets) {
      if (target > 0) design.params.target_quads = target;
      else design.params.target_quads.reset();
      std::vector<double> seconds;
      nlohmann::json timings, quads;
      bool failed = false;
      for (int r = 0; r < runs; ++r) {
        mf::Timer t;
        mf::PipelineResult result = mf::runPipeline(loaded.mesh, design, options);
        seconds.push_back(t.seconds());
        if (!result.status.ok()) {
          mf::bench::printBenchError("quads", name, "\"target_quads\":" + std::to_string(target) + ",", result.status.message);
          ++failures;
          failed = true;
          break;
        }
        timings = result.report["timings_s"];
        quads = result.report["quads"];
        const mf::QuadrangulateResult& q = result.quads;
        quads["singularities"] = q.singularities;
        quads["integer_variables"] = q.integerVariables;
        quads["unroundable"] = q.unroundable;
        quads["folding_roundings"] = q.foldingRoundings;
        quads["dropped_iso_lines"] = q.droppedIsoLines;
        quads["solves"] = q.solves;
        quads["folds_before_rounding"] = q.foldsBeforeRounding;
        quads["max_integer_residual"] = q.maxIntegerResidual;
        for (auto& p : quads["problems"]) p.erase("faces");
      }
      if (failed) continue;
      std::sort(seconds.begin(), seconds.end());
      double median = runs % 2 ? seconds[runs / 2] : 0.5 * (seconds[runs / 2 - 1] + seconds[runs / 2]);
      std::printf("{\"bench\":\"native\",\"what\":\"quads\",\"mesh\":\"%s\",\"faces\":%zu,\"target_quads\":%ld,\"runs\":%d,"
                  "\"median_s\":%.6f,\"min_s\":%.6f,\"max_s\":%.6f,\"timings_s\":%s,\"quads\":%s}\n",
                  name.c_str(), loaded.mesh.n_faces(), target, runs, median, seconds.front(), seconds.back(),
                  timings.dump().c_str(), quads.dump().c_str());
      std::fflush(stdout);
    }
  }
  return failures ? 1 : 0;
}
