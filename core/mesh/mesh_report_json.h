// meshReportToJson: the load report as JSON, the "mesh" block of the report keys in DESIGN.md
// plus what the loader found:
//   {"mesh": {"faces", "vertices", "edges", "boundary_loops", "components", "euler_characteristic",
//             "genus", "bbox_diagonal", "format", "binary"},
//    "problems": [{"kind", "message", "count", "where"}], "repairs": [same]}
#pragma once
#include <nlohmann/json.hpp>

#include "core/mesh/load_mesh.h"

namespace mf {

nlohmann::json meshReportToJson(const MeshReport& report);

}  // namespace mf
