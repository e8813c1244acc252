// `metricframe info MESH [--json]`: load and validate MESH, print what the loader found.
// Without --json a readable summary on stdout; with --json meshReportToJson() (also on failure,
// so tools see the problems). A refused mesh exits 2 with one line on stderr.
#include <cstdio>
#include <cstring>
#include <string>

#include "cli/commands.h"
#include "core/mesh/load_mesh.h"
#include "core/mesh/mesh_report_json.h"

namespace {

void printInfoUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: metricframe info MESH [--json]\n"
               "  loads MESH (OBJ, OFF, PLY ascii/binary, STL ascii/binary), validates it and prints\n"
               "  faces, vertices, edges, boundary loops, components, Euler characteristic, genus,\n"
               "  bounding box diagonal and every repair or problem; --json prints the same as JSON\n");
}

void printProblems(const char* title, const std::vector<mf::MeshProblem>& ps) {
  for (const mf::MeshProblem& p : ps) std::printf("  %s %s: %s\n", title, p.kind.c_str(), p.message.c_str());
}

}  // namespace

int runInfoCommand(int argc, char** argv) {
  std::string path;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--json")) {
      json = true;
    } else if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      printInfoUsage(stdout);
      return mf::cli::kExitOk;
    } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
      std::fprintf(stderr, "metricframe info: unknown option '%s'\n", argv[i]);
      return mf::cli::kExitBadInput;
    } else if (path.empty()) {
      path = argv[i];
    } else {
      std::fprintf(stderr, "metricframe info: one mesh only (got '%s' and '%s')\n", path.c_str(), argv[i]);
      return mf::cli::kExitBadInput;
    }
  }
  if (path.empty()) {
    printInfoUsage(stderr);
    return mf::cli::kExitBadInput;
  }

  mf::LoadMeshResult r = mf::loadMeshFromFile(path);
  const mf::MeshReport& rep = r.report;
  if (json) {
    std::printf("%s\n", mf::meshReportToJson(rep).dump(2).c_str());
  } else if (r.status.ok()) {
    std::printf("%s: %s (%s)\n", path.c_str(), mf::meshFormatName(rep.format), rep.binary ? "binary" : "text");
    std::printf("  faces %zu, vertices %zu, edges %zu\n", rep.faces, rep.vertices, rep.edges);
    std::printf("  boundary loops %zu, components %zu, Euler characteristic %ld, genus %ld\n", rep.boundary_loops,
                rep.components, rep.euler_characteristic, rep.genus);
    std::printf("  bounding box diagonal %.6g\n", rep.bbox_diagonal);
    if (rep.repairs.empty()) std::printf("  no repairs needed\n");
    printProblems("repaired", rep.repairs);
  }
  if (!r.status.ok()) {
    std::fprintf(stderr, "metricframe: %s: %s\n", path.c_str(), r.status.message.c_str());
    return r.status.code == mf::StatusCode::Internal ? mf::cli::kExitInternal : mf::cli::kExitBadInput;
  }
  return mf::cli::kExitOk;
}
