// bench_quads_param: the quads stage alone (cut graph, seamless map with its density retries,
// extraction) on one field, with ParameterizeOptions variants side by side, so that an old and a new
// parameterization are compared on the same field inside one binary. The field is solved once per
// mesh (metric + field, as the CLI does with the same --auto design); each variant then runs
// quadrangulate() on it. One JSON line per mesh and variant:
//   {"bench":"native","what":"quads_param","mesh":…,"variant":…,"param_s":…,"param_cpu_s":…,
//    "work":{solves, analyses, back_solves, block_solves, stiffening_solves, restarts, fold_checks, eliminate_s,
//            analyze_s, factorize_s, trial_s, fold_check_s, assemble_s},
//    "quads":{count, pure_quad, manifold, closed, repaired_regions, repaired_quads, flipped_faces,
//             min_scaled_jacobian, angle_deviation_deg, irregular_vertices, density_retries, singularities, …}}
//   bench_quads_param [--auto curvature,features,boundary] [--target-quads N] [--threads T]
//                     [--feature-min-length REL] [--progress] [--variants current,legacy] MESH...
// Variants: "current" (the defaults), "prev" (46e1b5e's: one back-solve per trial rounding, an undone
// stiffening round and the end of rounding each one more factorization), "head" (HEAD fdad0e3's: no work cap), "legacy" (the defaults
// before batched rounding and the in-place stiffening updates: see variantOptions), and
// "current+key=value+…" for exploration (keys in variantOptions). --feature-min-length REL sets the
// design's feature_min_length_rel (0: every feature edge, the stress case); --progress prints the
// stage's progress on stderr with seconds since its start (a phase profile). CPU time is the process's user + system time of the stage,
// so with --threads 1 it is comparable under load; wall time is printed beside it.
#include <sys/resource.h>

#include <algorithm>
#include <array>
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
#include "core/quads/quadrangulate.h"

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: bench_quads_param [--auto curvature,features,boundary] [--target-quads N] [--threads T] "
               "[--feature-min-length REL] [--variants current,prev,head,legacy] [--progress] MESH...\n");
  return 2;
}

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The options a variant names; false when the name is unknown.
bool variantOptions(const std::string& name, mf::ParameterizeOptions& o) {
  if (name == "current") return true;
  if (name == "head") {  // HEAD fdad0e3's defaults: in-mesh-order elimination, no work cap
    o.defer_integer_constraints = false;
    o.max_factorizations = 1 << 30;
    return true;
  }
  if (name == "prev") {  // 46e1b5e's defaults: one back-solve per trial rounding, one more factorization after
                         // the last rounding
    o.trial_block = 1;
    o.resolve_after_rounding = true;
    return true;
  }
  if (name == "legacy") {
    o.incremental_assembly = false;
    o.min_batch = 0;
    o.defer_integer_constraints = false;
    o.max_factorizations = 1 << 30;
    return true;
  }
  // Exploration: "current+key=value+…" sets single options on top of the defaults.
  if (name.rfind("current+", 0) == 0) {
    std::stringstream list(name.substr(8));
    std::string item;
    while (std::getline(list, item, '+')) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) return false;
      const std::string key = item.substr(0, eq);
      const double v = std::atof(item.c_str() + eq + 1);
      if (key == "footprint") o.batch_max_footprint = static_cast<int>(v);
      else if (key == "rings") o.batch_separation_rings = static_cast<int>(v);
      else if (key == "overlap") o.batch_overlap_seams = v != 0;
      else if (key == "min_batch") o.min_batch = static_cast<int>(v);
      else if (key == "threshold") o.batch_threshold = v;
      else if (key == "refactor") o.refactor_every = static_cast<int>(v);
      else if (key == "round") o.round_integers = v != 0;
      else if (key == "defer") o.defer_integer_constraints = v != 0;
      else if (key == "cap") o.max_factorizations = static_cast<int>(v);
      else if (key == "features") o.align_features = v != 0;
      else if (key == "iso_relax") o.iso_relaxation_rounds = static_cast<int>(v);
      else if (key == "round_relax") o.rounding_relaxation_rounds = static_cast<int>(v);
      else if (key == "stiffen") o.stiffening_rounds = static_cast<int>(v);
      else if (key == "trial_block") o.trial_block = static_cast<int>(v);
      else if (key == "resolve") o.resolve_after_rounding = v != 0;
      else if (key == "low_rank") o.low_rank_stiffening = v != 0;
      else if (key == "low_rank_columns") o.low_rank_max_columns = static_cast<int>(v);
      else return false;
    }
    return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  std::string autos = "curvature,features,boundary";
  std::vector<std::string> meshes, variants{"current", "legacy"};
  long target = 0;
  int threads = 0;
  bool progressLines = false;
  double featureMinLength = -1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--auto") && i + 1 < argc) {
      autos = argv[++i];
    } else if (!std::strcmp(argv[i], "--target-quads") && i + 1 < argc) {
      target = std::atol(argv[++i]);
    } else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--feature-min-length") && i + 1 < argc) {
      featureMinLength = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--progress")) {
      progressLines = true;
    } else if (!std::strcmp(argv[i], "--variants") && i + 1 < argc) {
      variants.clear();
      std::stringstream list(argv[++i]);
      std::string item;
      while (std::getline(list, item, ',')) variants.push_back(item);
    } else if (argv[i][0] == '-') {
      return usage();
    } else {
      meshes.push_back(argv[i]);
    }
  }
  mf::ParameterizeOptions probe;
  for (const std::string& v : variants)
    if (!variantOptions(v, probe)) {
      std::fprintf(stderr, "bench_quads_param: unknown variant '%s' (current, prev, head, legacy)\n", v.c_str());
      return 2;
    }
  if (meshes.empty()) return usage();
  int failures = 0;
  for (const std::string& path : meshes) {
    const std::string name = path.substr(path.find_last_of('/') + 1);
    mf::LoadMeshResult loaded = mf::loadMeshFromFile(path);
    if (!loaded.status.ok()) {
      mf::bench::printBenchError("quads_param", name, "", loaded.status.message);
      ++failures;
      continue;
    }
    mf::Design design = mf::bench::designFromAutos(autos);
    if (featureMinLength >= 0) design.params.feature_min_length_rel = featureMinLength;
    mf::PipelineOptions po;  // metric + field only: the field every variant shares
    mf::Timer tField;
    mf::PipelineResult field = mf::runPipeline(loaded.mesh, design, po);
    if (!field.status.ok()) {
      mf::bench::printBenchError("quads_param", name, "", field.status.message);
      ++failures;
      continue;
    }
    const double fieldSeconds = tField.seconds();
    std::vector<std::array<mf::Vec2, 3>> firstUV;  // the first variant's map, to compare the others with
    for (const std::string& variant : variants) {
      mf::ParameterizeOptions options;
      variantOptions(variant, options);
      if (target > 0) options.target_quads = target;
      if (threads > 0) options.threads = threads;
      const double cpu0 = cpuSeconds();
      mf::Timer t;
      // --progress: the stage's reports on stderr with the seconds since its start, at most one per
      // message and 5 % of fraction (a phase profile without a profiler).
      std::string lastMessage;
      double lastFraction = -1;
      mf::ProgressCallback progress;
      if (progressLines)
        progress = [&](const mf::Progress& p) {
          if (p.message != lastMessage || p.fraction >= lastFraction + 0.05) {
            std::fprintf(stderr, "[%8.2f s] %s %.3f %s\n", t.seconds(), p.stage.c_str(), p.fraction, p.message.c_str());
            lastMessage = p.message;
            lastFraction = p.fraction;
          }
          return mf::ProgressAction::Continue;
        };
      mf::QuadrangulateResult q = mf::quadrangulate(loaded.mesh, field.geometry, field.field, options, progress);
      const double wall = t.seconds(), cpu = cpuSeconds() - cpu0;
      if (!q.status.ok()) {
        mf::bench::printBenchError("quads_param", name, "\"variant\":\"" + variant + "\",", q.status.message);
        ++failures;
        continue;
      }
      const mf::ParameterizeResult& p = q.parameterization;
      nlohmann::json work = {
          {"solves", p.solves},           {"analyses", p.analyses},
          {"back_solves", p.backSolves},  {"block_solves", p.blockSolves},
          {"stiffening_solves", p.stiffeningSolves},
          {"restarts", p.restarts},       {"fold_checks", p.foldChecks},
          {"batches", p.batches},         {"rejected_batches", p.rejectedBatches},
          {"batched_roundings", p.batchedRoundings}, {"batch_taken_back", p.batchTakenBack},
          {"eliminate_s", p.eliminateSeconds}, {"analyze_s", p.analyzeSeconds},
          {"factorize_s", p.factorizeSeconds}, {"trial_s", p.trialSeconds},
          {"fold_check_s", p.foldCheckSeconds}, {"assemble_s", p.assembleSeconds},
          {"low_rank_solves", p.lowRankSolves}, {"low_rank_columns", p.lowRankColumns},
          {"low_rank_s", p.lowRankSeconds}, {"low_rank_residual", p.lowRankResidual},
          {"free_variables", p.freeVariables}, {"free_integers", p.freeIntegers},
          {"iso_line_edges", p.isoLineEdges}, {"relaxed_iso_lines", p.relaxedIsoLines},
          {"elimination_terms", p.eliminationTerms}, {"longest_expression", p.longestExpression},
          {"system_nnz", p.systemNonZeros}, {"factor_nnz", p.factorEntries}, {"factor_gflop", 1e-9 * p.factorFlops},
      };
      std::size_t open = 0;
      for (const auto& pr : q.problems) open += pr.count;
      // The largest uv difference (grid cells) from the first variant's map, when both are on the same faces.
      double uvDiff = -1;
      if (firstUV.empty()) {
        firstUV = q.map.uv;
      } else if (firstUV.size() == q.map.uv.size()) {
        uvDiff = 0;
        for (std::size_t t = 0; t < firstUV.size(); ++t)
          for (int k = 0; k < 3; ++k) uvDiff = std::max(uvDiff, (firstUV[t][k] - q.map.uv[t][k]).norm());
      }
      work["uv_max_diff_vs_first"] = uvDiff;
      nlohmann::json quads = {
          {"count", q.quality.count},
          {"pure_quad", q.quality.pureQuad},
          {"manifold", q.quality.manifold},
          {"closed", q.quality.closed},
          {"repaired_regions", q.quality.repairedRegions},
          {"repaired_quads", q.quality.repairedQuads},
          {"open_problem_faces", open},
          {"flipped_faces", q.map.flippedFaces.size()},
          {"min_scaled_jacobian", q.quality.minScaledJacobian},
          {"angle_deviation_deg", q.quality.angleDeviationMeanDeg},
          {"irregular_vertices", q.quality.irregularVertices},
          {"density_retries", q.densityRetries},
          {"work_capped", q.workCapped},
          {"singularities", q.singularities},
          {"integer_variables", q.integerVariables},
          {"folding_roundings", q.foldingRoundings},
          {"folds_before_rounding", q.foldsBeforeRounding},
          {"dropped_iso_lines", q.droppedIsoLines},
          {"max_integer_residual", q.maxIntegerResidual},
      };
      std::printf("{\"bench\":\"native\",\"what\":\"quads_param\",\"mesh\":\"%s\",\"faces\":%zu,\"variant\":\"%s\","
                  "\"field_s\":%.3f,\"param_s\":%.3f,\"extract_s\":%.3f,\"stage_wall_s\":%.3f,\"stage_cpu_s\":%.3f,"
                  "\"work\":%s,\"quads\":%s}\n",
                  name.c_str(), loaded.mesh.n_faces(), variant.c_str(), fieldSeconds, q.parameterizationSeconds,
                  q.extractionSeconds, wall, cpu, work.dump().c_str(), quads.dump().c_str());
      std::fflush(stdout);
    }
  }
  return failures ? 1 : 0;
}
