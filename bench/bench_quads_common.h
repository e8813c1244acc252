// Shared by bench_quads and bench_quads_param: the design an --auto list names, and the JSON error
// line both print for a mesh (or a mesh and a variant / target) that could not be run.
#pragma once
#include <cstdio>
#include <string>

#include "core/design/design.h"
#include <nlohmann/json.hpp>

namespace mf::bench {

// "curvature,features,boundary" (any subset) → a design with those automatic constraints.
inline Design designFromAutos(const std::string& autos) {
  Design design;
  design.autos.curvature = autos.find("curvature") != std::string::npos;
  design.autos.features = autos.find("features") != std::string::npos;
  design.autos.boundary = autos.find("boundary") != std::string::npos;
  return design;
}

// {"bench":"native","what":WHAT,"mesh":MESH,<extra>"error":MESSAGE}; extra: preformatted
// `"key":value,` pairs (or empty).
inline void printBenchError(const char* what, const std::string& mesh, const std::string& extra, const std::string& message) {
  std::printf("{\"bench\":\"native\",\"what\":\"%s\",\"mesh\":\"%s\",%s\"error\":%s}\n", what, mesh.c_str(), extra.c_str(),
              nlohmann::json(message).dump().c_str());
  std::fflush(stdout);
}

}  // namespace mf::bench
