#include "core/mesh/mesh_report_json.h"

namespace mf {

namespace {
nlohmann::json problemsToJson(const std::vector<MeshProblem>& ps) {
  nlohmann::json a = nlohmann::json::array();
  for (const MeshProblem& p : ps)
    a.push_back({{"kind", p.kind}, {"message", p.message}, {"count", p.count}, {"where", p.where}});
  return a;
}
}  // namespace

nlohmann::json meshReportToJson(const MeshReport& r) {
  nlohmann::json j;
  j["mesh"] = {{"faces", r.faces},
               {"vertices", r.vertices},
               {"edges", r.edges},
               {"boundary_loops", r.boundary_loops},
               {"components", r.components},
               {"euler_characteristic", r.euler_characteristic},
               {"genus", r.genus},
               {"bbox_diagonal", r.bbox_diagonal},
               {"format", meshFormatName(r.format)},
               {"binary", r.binary}};
  j["problems"] = problemsToJson(r.problems);
  j["repairs"] = problemsToJson(r.repairs);
  return j;
}

}  // namespace mf
