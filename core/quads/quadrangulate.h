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
  std::vector<QuadProblem> problems;     // what is still wrong with the output, where and why (empty: valid mesh)
  std::vector<QuadProblem> repairs;      // regions closed by a quad patch (valid, but not the field-aligned grid)
  std::vector<QuadProblem> mapProblems;  // the integer-grid map's own problems the repair worked around
  double gridSpacing = 0;
  double parameterizationSeconds = 0, extractionSeconds = 0;
  int singularities = 0;             // singular vertices of the combed field (cut graph)
  int integerVariables = 0;          // integer conditions met (ParameterizeResult)
  int unroundable = 0;               // integer conditions left continuous
  int foldingRoundings = 0;          // roundings kept although they fold faces
  int droppedIsoLines = 0;           // feature / boundary edges left off the grid (would collapse a face, or freed
                                     // because the continuous map folded there: ParameterizeResult::relaxedIsoLines)
  int solves = 0;                    // linear solves of the parameterization
  int foldsBeforeRounding = 0;       // folded faces of the continuous map
  double maxIntegerResidual = 0;     // worst integer condition after rounding
  bool workCapped = false;           // a restart or density retry was skipped (ParameterizeOptions::max_factorizations)
  int densityRetries = 0;            // finer grids tried: holes left, a component remeshed or a patch over 10 % of the faces
  ParameterizeResult parameterization;  // the kept attempt's diagnostics (its map moved to `map`), with the work
                                        // (solves, back-solves, analyses, timings) of every attempt summed
};

QuadrangulateResult quadrangulate(const Mesh& mesh, const Geometry& geometry, const FrameField& field,
                                  const ParameterizeOptions& options, const ProgressCallback& progress = {},
                                  const ExtractQuadsOptions& extraction = {});

// Wavefront OBJ texts: the quad mesh, and the input mesh with per-corner UVs (vt per corner).
std::string quadMeshToObj(const QuadMesh& quads);
std::string uvMeshToObj(const Mesh& mesh, const SeamlessMap& map);

}  // namespace mf
