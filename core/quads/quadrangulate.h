// quadrangulate: frame field → cut graph → seamless integer-grid map → quad mesh → quality
// (paper Sec. 5.1). The pipeline's last stage.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/curve_coverage.h"
#include "core/quads/cut_graph.h"
#include "core/quads/extract_quads.h"
#include "core/quads/parameterize.h"
#include "core/quads/quad_quality.h"
#include "core/quads/snap_to_curves.h"

namespace mf {

// Before the cut graph (refine_for_parameterization.h; runPipeline applies them). Measured on
// plate_holes (CLI, --auto curvature,features,boundary; before: the whole mesh remeshed, 3,756
// quads): both rules on, edges to 1 cell: 989 quads, 2 repairs (104 quads), min scaled Jacobian
// 0.026, Hausdorff 0.017, 13 s CPU; edges to 1.5 cells: remeshed again (18,438); no thin-strip rule:
// remeshed (25,932). The other 13 shared meshes outside messy/ refine nothing (longest edge < 8
// cells: skull 5.5, rockerarm 4.7) and keep their quads, except cat_head, whose crease strips set
// the cell: 359 quads after 2 retries → 396 with none (Hausdorff 0.0256 → 0.0276).
struct RefineOptions {
  double max_edge_cells = 1;    // refine to edges ≤ this many default cells (0: never refine, as before)
  double trigger_cells = 8;     // ... only when some edge is longer than this many cells
  bool thin_strips = true;      // default density (neither target_quads nor quad_size): cell ≤ strip width / strip_cells
  double strip_cells = 2;
  double strip_area_share = 0.05;     // ... when the strips cover at least this share of the area
  double max_strip_refinement = 4;    // ... and the cell at least the default / this
  bool planar_delaunay = true;  // the refinement first flips edges inside planes to Delaunay (refine_for_parameterization.h)
};

struct QuadrangulateResult {
  Status status;
  QuadMesh quads;
  SeamlessMap map;
  QuadQuality quality;
  CurveCoverage curves;                  // the input's feature and boundary curves on quad edges (curve_coverage.h),
                                         // after snapping
  SnapToCurvesResult snapped;            // the curve stretches the quads were moved back onto (snap_to_curves.h)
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
  int refinedFaces = 0;              // input faces split for the parameterization (0: the input mesh as is)
  std::vector<int> parentFace;       // when refined: per refined face its input face
  std::shared_ptr<const Mesh> refinedMesh;  // when refined: the mesh `map` and `parameterization` are on (else the input)
  double stripWidth = 0;             // featureStripWidth's width (0: none, or not measured)
  double stripSpacing = 0;           // the default cell the thin-strip rule set (0: the rule did not apply)
  ParameterizeResult parameterization;  // the kept attempt's diagnostics (its map moved to `map`), with the work
                                        // (solves, back-solves, analyses, timings) of every attempt summed
};

QuadrangulateResult quadrangulate(const Mesh& mesh, const Geometry& geometry, const FrameField& field,
                                  const ParameterizeOptions& options, const ProgressCallback& progress = {},
                                  const ExtractQuadsOptions& extraction = {});

// The grid spacing h quadrangulate would use (parameterize's rule on these frames), lowered by the
// thin-strip rule when neither a density nor a cell size is given; and the edge bound (frame units)
// to refine to before the field is solved again for the parameterization (0: no refinement needed).
struct QuadSpacing {
  double h = 0;
  double stripWidth = 0, stripSpacing = 0;  // see QuadrangulateResult
  double refineEdge = 0;
};
QuadSpacing quadSpacing(const Mesh& mesh, const Geometry& geometry, const FrameField& field,
                        const ParameterizeOptions& options, const RefineOptions& refine = {});

// A result computed on a refined mesh (refine_for_parameterization.h), its face ids (quad vertices'
// faces, problem and repair lists, flipped faces) mapped to the input faces, deduplicated.
void mapQuadsToInput(QuadrangulateResult& r, const FaceData<int>& parent, std::shared_ptr<const Mesh> refinedMesh);

// How clean a result is, lower is better (the density retries' ranking): 0 clean, 1 clean but one
// repair patch over a tenth of `faces` (the faces of the mesh it was computed on), 2 holes left
// open, 3 a component remeshed (each triangle split into quads).
int quadOutcomeClass(const QuadrangulateResult& r, std::size_t faces);

// Wavefront OBJ texts: the quad mesh (its repair patches as groups "g repair_K", K the index in
// report quads.repairs, the rest "g grid"; no groups when there is no patch), and the mesh with
// per-corner UVs (vt per corner): the input mesh, or QuadrangulateResult::refinedMesh when the input
// was refined (the map lives on it).
std::string quadMeshToObj(const QuadMesh& quads);
std::string uvMeshToObj(const Mesh& mesh, const SeamlessMap& map);

}  // namespace mf
