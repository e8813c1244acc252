// parseDesign / designToJson: the design file (format "metricframe-design", version 1), documented
// by schema/design.schema.json. Unknown keys, wrong types, non-finite numbers, face ids outside
// [0, faceCount) and out-of-range parameters are refused with a message naming the field by its
// JSON path (e.g. "directions[3].face: 90210 is not a face (mesh has 5856)").
#pragma once
#include <string>

#include "core/common/status.h"
#include "core/design/design.h"

namespace mf {

struct DesignResult {
  Status status;
  Design design;
};

// faceCount < 0: face ids are not checked (the mesh is not known yet).
DesignResult parseDesign(const std::string& jsonText, long faceCount = -1);
std::string designToJson(const Design& design);

}  // namespace mf
