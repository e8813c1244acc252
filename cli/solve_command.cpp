// `metricframe solve MESH [--design D.json] [--auto curvature,features,boundary] [--symmetry N]
//  [--out-field F.json] [--report R.json] [--quads] [--target-quads N] [--quad-size H]
//  [--out-quads Q.obj] [--out-uv UV.obj] [--no-snap-curves] [--progress | --quiet]`:
// load MESH, read the design, run the pipeline (core/pipeline/run_pipeline.h), write the field
// (docs/field-format.md) and the report (docs/report-format.md), print a one-line summary.
// Exit 0 ok; 2 bad input with one line on stderr ("metricframe: <file>: <reason>"); 3 internal.
// Progress of the stages goes to stderr: rewritten in place on a terminal, one line per update with
// --progress (for logs), never with --quiet; a refusal is still one line when stderr is not a terminal.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "cli/commands.h"
#include "core/common/timer.h"
#include "core/design/parse_design.h"
#include "core/field/solve_field.h"
#include "core/mesh/load_mesh.h"
#include "core/pipeline/run_pipeline.h"

namespace {

void printSolveUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: metricframe solve MESH [options]\n"
               "  --design D.json       design file (format metricframe-design, version 1)\n"
               "  --auto LIST           automatic constraints, comma separated: curvature, features, boundary\n"
               "                        curvature: principal-curvature frames on every face (metric stage)\n"
               "  --symmetry N          N of the N-RoSy field (default: the design's, 4)\n"
               "  --out-field F.json    write the field (docs/field-format.md)\n"
               "  --report R.json       write the report (docs/report-format.md)\n"
               "  --quads               quadrangulate (seamless integer-grid map + quad extraction)\n"
               "  --target-quads N      quad density: about N quads (default #faces / 5, at least 100)\n"
               "  --quad-size H         or: grid spacing in world units for a unit frame\n"
               "  --out-quads Q.obj     write the quad mesh (implies --quads)\n"
               "  --out-uv UV.obj       write the mesh with per-corner UVs: the input, or its refinement when quads.refined_faces > 0 (implies --quads)\n"
               "  --no-snap-curves      keep the quads where the map put them: no quad vertex moved back onto a\n"
               "                        feature curve after extraction (the quads then follow --out-uv's iso-lines exactly)\n"
               "  --progress            print each stage's progress on stderr, a line per update (default:\n"
               "                        only when stderr is a terminal, rewritten in place)\n"
               "  --quiet               no progress, even on a terminal\n"
               "prints one line: faces, singularities, index sum (= Euler characteristic), time\n");
}

int bad(const std::string& where, const std::string& why) {
  std::fprintf(stderr, "metricframe: %s: %s\n", where.c_str(), why.c_str());
  return mf::cli::kExitBadInput;
}

int fromStatus(const std::string& where, const mf::Status& s) {
  std::fprintf(stderr, "metricframe: %s: %s\n", where.c_str(), s.message.c_str());
  return s.code == mf::StatusCode::InvalidInput ? mf::cli::kExitBadInput : mf::cli::kExitInternal;
}

bool writeFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  return static_cast<bool>(out);
}

// Prints the pipeline's progress on stderr: the first report of each stage and then at most one
// per `kInterval` seconds, each with the time since the start. On a terminal the line is rewritten
// in place (\r, cleared at the end); otherwise each update is its own line.
class ProgressPrinter {
public:
  explicit ProgressPrinter(bool inPlace) : inPlace_(inPlace) {}
  mf::ProgressAction operator()(const mf::Progress& p) {
    const double now = clock_.seconds();
    if (p.stage == stage_ && now - last_ < kInterval) return mf::ProgressAction::Continue;
    stage_ = p.stage;
    last_ = now;
    char line[200];
    std::snprintf(line, sizeof line, "metricframe: [%6.1f s] %-16s %3.0f%%  %s", now, p.stage.c_str(),
                  100.0 * std::clamp(p.fraction, 0.0, 1.0), p.message.substr(0, 100).c_str());
    if (inPlace_) {
      std::fprintf(stderr, "\r%-*s", static_cast<int>(width_), line);
      width_ = std::max(width_, std::strlen(line));
    } else {
      std::fprintf(stderr, "%s\n", line);
    }
    std::fflush(stderr);
    return mf::ProgressAction::Continue;
  }
  // Clears the in-place line, so what follows starts on a clean line.
  void finish() {
    if (inPlace_ && width_ > 0) std::fprintf(stderr, "\r%*s\r", static_cast<int>(width_), "");
    width_ = 0;
  }

private:
  static constexpr double kInterval = 0.5;
  bool inPlace_;
  mf::Timer clock_;
  std::string stage_;
  double last_ = -1;
  std::size_t width_ = 0;
};

}  // namespace

int runSolveCommand(int argc, char** argv) {
  std::string meshPath, designPath, autoList, outField, outReport, symmetryText, outQuads, outUv, targetText, sizeText;
  bool quads = false;
  bool haveSymmetry = false;
  bool progressLines = false, quiet = false, snapCurves = true;
  auto value = [&](int& i, std::string& into) {
    if (i + 1 >= argc) return false;
    into = argv[++i];
    return true;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      printSolveUsage(stdout);
      return mf::cli::kExitOk;
    } else if (a == "--design") {
      if (!value(i, designPath)) return bad("--design", "needs a file name");
    } else if (a == "--auto") {
      if (!value(i, autoList)) return bad("--auto", "needs a list (features,boundary)");
    } else if (a == "--symmetry") {
      if (!value(i, symmetryText)) return bad("--symmetry", "needs a number");
      haveSymmetry = true;
    } else if (a == "--out-field") {
      if (!value(i, outField)) return bad("--out-field", "needs a file name");
    } else if (a == "--report") {
      if (!value(i, outReport)) return bad("--report", "needs a file name");
    } else if (a == "--quads") {
      quads = true;
    } else if (a == "--progress") {
      progressLines = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--no-snap-curves") {
      snapCurves = false;
    } else if (a == "--out-quads") {
      if (!value(i, outQuads)) return bad("--out-quads", "needs a file name");
      quads = true;
    } else if (a == "--out-uv") {
      if (!value(i, outUv)) return bad("--out-uv", "needs a file name");
      quads = true;
    } else if (a == "--target-quads") {
      if (!value(i, targetText)) return bad("--target-quads", "needs a number");
    } else if (a == "--quad-size") {
      if (!value(i, sizeText)) return bad("--quad-size", "needs a number");
    } else if (a.size() > 1 && a[0] == '-') {
      return bad(a, "unknown option (try metricframe solve --help)");
    } else if (meshPath.empty()) {
      meshPath = a;
    } else {
      return bad(a, "one mesh only (already have '" + meshPath + "')");
    }
  }
  if (meshPath.empty()) return bad("solve", "no mesh given (try metricframe solve --help)");

  mf::Timer total;
  mf::Timer tLoad;
  mf::LoadMeshResult loaded = mf::loadMeshFromFile(meshPath);
  const double loadSeconds = tLoad.seconds();
  if (!loaded.status.ok()) return fromStatus(meshPath, loaded.status);
  const long faces = static_cast<long>(loaded.mesh.n_faces());

  mf::Design design;
  if (!designPath.empty()) {
    std::ifstream in(designPath, std::ios::binary);
    if (!in) return bad(designPath, "cannot read the design file");
    std::stringstream text;
    text << in.rdbuf();
    mf::DesignResult parsed = mf::parseDesign(text.str(), faces);
    if (!parsed.status.ok()) return fromStatus(designPath, parsed.status);
    design = parsed.design;
  }
  if (!autoList.empty()) {
    std::stringstream list(autoList);
    std::string item;
    while (std::getline(list, item, ',')) {
      if (item == "features") {
        design.autos.features = true;
      } else if (item == "boundary") {
        design.autos.boundary = true;
      } else if (item == "curvature") {
        design.autos.curvature = true;
      } else {
        return bad("--auto", "unknown item '" + item + "' (features, boundary, curvature)");
      }
    }
  }
  if (haveSymmetry) {
    char* end = nullptr;
    const long n = std::strtol(symmetryText.c_str(), &end, 10);
    if (symmetryText.empty() || *end != '\0' || n < 1 || n > mf::kMaxSymmetry)
      return bad("--symmetry", "'" + symmetryText + "' is not an integer in [1, " + std::to_string(mf::kMaxSymmetry) + "]");
    design.params.symmetry = static_cast<int>(n);
  }

  if (!targetText.empty()) {
    char* end = nullptr;
    const long n = std::strtol(targetText.c_str(), &end, 10);
    if (*end != '\0' || n < 1 || n > 100'000'000) return bad("--target-quads", "'" + targetText + "' is not a count in [1, 1e8]");
    design.params.target_quads = n;
  }
  if (!sizeText.empty()) {
    char* end = nullptr;
    const double h = std::strtod(sizeText.c_str(), &end);
    if (*end != '\0' || !(h > 0) || !std::isfinite(h)) return bad("--quad-size", "'" + sizeText + "' is not a positive length");
    design.params.quad_size = h;
  }
  mf::PipelineOptions options;
  options.quads = quads;
  options.metric = true;
  options.extraction.snap_to_curves = snapCurves;
  const bool terminal = isatty(fileno(stderr)) != 0;
  ProgressPrinter printer(/*inPlace=*/terminal && !progressLines);
  mf::ProgressCallback progress;
  if (!quiet && (progressLines || terminal)) progress = [&printer](const mf::Progress& p) { return printer(p); };
  mf::PipelineResult result = mf::runPipeline(loaded.mesh, design, options, progress);
  printer.finish();
  // A stage's refusal may concern the mesh or the design (e.g. a constraint the metric cannot meet):
  // name both files.
  if (!result.status.ok()) return fromStatus(designPath.empty() ? meshPath : meshPath + " with " + designPath, result.status);

  nlohmann::json report = result.report;
  report["timings_s"]["load"] = loadSeconds;
  report["timings_s"]["total"] = total.seconds();
  if (!outField.empty() && !writeFile(outField, mf::fieldToJson(loaded.mesh, result).dump()))
    return bad(outField, "cannot write the field file");
  if (!outReport.empty() && !writeFile(outReport, report.dump(2) + "\n"))
    return bad(outReport, "cannot write the report file");

  if (!outQuads.empty() && !writeFile(outQuads, mf::quadMeshToObj(result.quads.quads)))
    return bad(outQuads, "cannot write the quad mesh");
  if (!outUv.empty() && !writeFile(outUv, mf::uvMeshToObj(result.quads.refinedMesh ? *result.quads.refinedMesh : loaded.mesh, result.quads.map)))
    return bad(outUv, "cannot write the UV mesh");
  if (result.hasQuads) {
    const auto& q = result.quads.quality;
    std::printf("%s: %zu quads, %s, %s, %zu irregular vertices, min scaled Jacobian %.3f\n", meshPath.c_str(), q.count,
                q.pureQuad ? "pure quad" : "NOT clean", q.manifold ? "manifold" : "NOT manifold", q.irregularVertices,
                q.minScaledJacobian);
    for (const auto& p : result.quads.problems) {
      std::string where;
      for (int f : p.faces) where += (where.empty() ? "" : ",") + std::to_string(f);
      std::fprintf(stderr, "metricframe: warning: quads: %s: %s (input faces %s%s)\n", p.kind.c_str(), p.message.c_str(),
                   where.c_str(), p.count > p.faces.size() ? ",..." : "");
    }
    // The curves on quad edges, on stdout with the summary (not a warning: the mesh is valid).
    const auto& cov = result.quads.curves;
    if (cov.gaps > 0) {
      std::string where;
      for (std::size_t i = 0; i < cov.faces.size() && i < 20; ++i) where += (i ? "," : "") + std::to_string(cov.faces[i]);
      std::string why;
      for (auto [n, what] : {std::pair{cov.gapEdgesFreed, "freed where pinning them folded the map"},
                             {cov.gapEdgesDropped, "dropped: they would collapse a face"},
                             {cov.gapEdgesInRepairs, "beside repair patches"},
                             {cov.gapEdgesOther, "where the grid misses a corner or cuts across"}})
        if (n) why += (why.empty() ? "" : ", ") + std::to_string(n) + " " + what;
      std::printf("%s: %zu of %zu feature and boundary curves leave the quad edges in %zu stretches over %zu input edges, "
                  "%.1f %% of their length (%s; input faces %s%s)\n",
                  meshPath.c_str(), cov.curvesWithGaps, cov.curves, cov.gaps, cov.gapEdges,
                  cov.gapLengthPct(), why.c_str(), where.c_str(),
                  cov.faces.size() > 20 ? ",..." : "");
    } else if (cov.curves > 0) {
      std::printf("%s: all %zu feature and boundary curves on quad edges\n", meshPath.c_str(), cov.curves);
    }
    const auto& snap = result.quads.snapped;
    if (snap.stretches > 0)
      std::printf("%s: %zu curve stretch%s brought onto quad edges after extraction, %zu quad vert%s moved onto %s\n",
                  meshPath.c_str(), snap.stretches, snap.stretches > 1 ? "es" : "", snap.vertices,
                  snap.vertices > 1 ? "ices" : "ex", snap.stretches > 1 ? "them" : "it");
  }
  const nlohmann::json& f = report["field"];
  std::printf("%s: %ld faces, N=%d, %zu singularities (%d on the boundary), index sum %g, %.3f s\n",
              meshPath.c_str(), faces, result.field.symmetry, result.field.singularities.size(),
              f.value("boundary_singularities", 0), f.value("index_sum", 0.0), total.seconds());
  return mf::cli::kExitOk;
}
