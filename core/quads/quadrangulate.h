// quadrangulate: frame field → cut graph → seamless integer-grid map → quad mesh → quality
// (paper Sec. 5.1). The pipeline's last stage.
#pragma once
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/cut_graph.h"
#include "core/quads/extract_quads.h"
#include "core/quads/parameterize.h"
#include "core/quads/quad_quality.h"

namespace mf {

struct QuadrangulateResult {
  Status status;
  QuadMesh quads;
  SeamlessMap map;
  QuadQuality quality;
  std::vector<QuadProblem> problems;  // where and why the extraction is not clean (empty when it is)
  double gridSpacing = 0;
  double parameterizationSeconds = 0, extractionSeconds = 0;
};

QuadrangulateResult quadrangulate(const Mesh& mesh, const Geometry& geometry, const FrameField& field,
                                  const ParameterizeOptions& options, const ProgressCallback& progress = {});

// Wavefront OBJ texts: the quad mesh, and the input mesh with per-corner UVs (vt per corner).
std::string quadMeshToObj(const QuadMesh& quads);
std::string uvMeshToObj(const Mesh& mesh, const SeamlessMap& map);

}  // namespace mf
