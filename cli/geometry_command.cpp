// `metricframe geometry MESH --json` (hidden, for tests): the Euclidean geometry of MESH as JSON,
//   {"mesh": {...}, "problems": [...], "repairs": [...]   (meshReportToJson, as `info --json`)
//    "thetaBar": [#E], "dihedral": [#E], "length": [#E], "area": [#F], "angleDefect": [#V]}
// with every double printed so that it reads back bit-identical (nlohmann's shortest round-trip
// form). tests/wasm/geometry_agreement.test.js compares it with the wasm module's geometry().
// Exit codes and the stderr line as cli/commands.h: 0 ok, 2 bad input or usage, 3 internal.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/mesh/mesh_report_json.h"

namespace {

constexpr const char* kUsage = "usage: metricframe geometry MESH --json";

int usageError(const std::string& why) {
  std::fprintf(stderr, "metricframe: geometry: %s (%s)\n", why.c_str(), kUsage);
  return mf::cli::kExitBadInput;
}

}  // namespace

// argv[0] is the subcommand name ("geometry"); the rest are its arguments.
int runGeometryCommand(int argc, char** argv) {
  std::string meshPath;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") json = true;
    else if (a == "-h" || a == "--help") { std::printf("%s\n", kUsage); return mf::cli::kExitOk; }
    else if (!a.empty() && a[0] == '-') return usageError("unknown option " + a);
    else if (meshPath.empty()) meshPath = a;
    else return usageError("more than one mesh given");
  }
  if (meshPath.empty()) return usageError("no mesh given");
  if (!json) return usageError("only --json output exists");

  const mf::LoadMeshResult loaded = mf::loadMeshFromFile(meshPath);
  if (!loaded.status.ok()) {
    std::fprintf(stderr, "metricframe: %s: %s\n", meshPath.c_str(), loaded.status.message.c_str());
    return mf::cli::kExitBadInput;
  }
  mf::GeometryOptions geometryOptions;
  geometryOptions.curvature_tensor = false;  // not part of this output
  const mf::GeometryResult g = mf::computeGeometry(loaded.mesh, geometryOptions);
  if (!g.status.ok()) {
    std::fprintf(stderr, "metricframe: %s: %s\n", meshPath.c_str(), g.status.message.c_str());
    return g.status.code == mf::StatusCode::InvalidInput ? mf::cli::kExitBadInput : mf::cli::kExitInternal;
  }
  nlohmann::json out = mf::meshReportToJson(loaded.report);
  out["thetaBar"] = g.geometry.thetaBar;
  out["dihedral"] = g.geometry.dihedral;
  out["length"] = g.geometry.length;
  out["area"] = g.geometry.area;
  out["angleDefect"] = g.geometry.angleDefect;
  std::cout << out.dump() << '\n';
  return std::cout.good() ? mf::cli::kExitOk : mf::cli::kExitInternal;
}
