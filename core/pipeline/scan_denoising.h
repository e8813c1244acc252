// Scan denoising for the field design (runPipeline's step between the field and the quads): on a
// scanned surface whose noise carries more curvature than the quad grid can resolve, the metric,
// the constraints and the field are designed on a Taubin-smoothed copy (smooth_mesh.h; same
// faces, edges and vertices) and the field is carried back to the input, where the cut graph, the
// parameterization and the quads are computed (and measured: the Hausdorff distance is to the input).
//
// Why: the smoothest cross field of a scan inherits its bumps. Around a bump of a few faces the
// Euclidean holonomy is the bump's integrated Gaussian curvature, and a ±1/4 singularity pair is
// cheaper than the twist once a cap carries about π/4; the bumps' rims also pass the feature
// angle and become (noise) feature curves the field must follow. The dragon (24,984 faces, ~5,000
// quads at the default density) gets 1,380 singularities with no constraint, 1,010 with
// --auto curvature,features,boundary; after cancelling the pairs closer than a cell 629 are left
// for 5,000 quads, the seams of the cut graph then couple the whole map (parameterize.h's work
// cap) and the extraction closes half the surface with one repair patch (Hausdorff 0.31 of the
// diagonal). A grid at that density does not resolve the bumps anyway.
//
// When (measureScanNoise): the curvature the smoothing removes, in quarter turns (the curvature
// one index-1/4 singularity absorbs), per quad of the density asked for:
//     noise = (Σ_v |K_v| − Σ_v |K̃_v|) / (π/2) / #quads,   K̃ the smoothed copy's angle defects,
// above ScanDenoisingOptions::min_noise_turns_per_quad. Measured (5 iterations, default density):
// dragon 0.16; bob_small 0.040, bunny 0.033, cat_head 0.029, skull 0.003, igea 0.003, spot,
// camelhead, rockerarm < 0.003; smoothing adds curvature on CAD parts (fandisk, plate_holes: their
// sharp corners spread) and removes none on planar ones (hele_shaw, flat_plate_holes, loop_strip):
// 0 there. The default 0.08 lies a factor 2 from both sides.
//
// Carrying the field back (transferFieldToInput): the face map A_t (faceMapToInput, the
// differential of the piecewise-linear map smoothed → input) takes every frame to F_t = A_t F̃_t
// and the field basis to G̃_t A_t⁻¹; the connection's transport angles between the field bases stay,
// re-expressed against the input's θ̄ so that no edge jumps by 2π (Connection::angle's rule), and
// the indices are recounted on the input (field_indices.h: Poincaré–Hopf holds there). The period
// jumps (FrameField::matching) are combinatorial and carry over as they are. The metric goes to
// g_t = A_t⁻ᵀ g̃_t A_t⁻¹ (the same lengths measured in the input's bases). The feature curves the
// parameterization makes iso-lines are the smoothed copy's (replaceFeatureCurves): the noise
// creases are gone there, and the field no longer follows them.
//
// Measured (CLI, --auto curvature,features,boundary, dragon, before → after): singularities 1,010
// → 524 (629 → 422 left after the pair cancellation of one cell), Hausdorff 0.307 → 0.058 of the
// diagonal, largest repair patch 12,332 → 1,629 faces, 1,746 → 4,467 quads, 85 → 22 s CPU, no
// longer work-capped. Tried: 10 and 20 Taubin pairs (473 and 444 singularities, Hausdorff 0.062 and
// 0.081: the smoother copy strays further from the input); smoothing only the connection the field
// is solved in, with the input's metric, constraints and features (1,010 → 888: the noise creases
// and curvature directions keep most pairs); a finer default density of 12–16 quads per remaining
// singularity (6,288–8,384 quads asked: Hausdorff 0.038, 0.058, 0.068, 0.021, 0.048, no trend).
#pragma once
#include <vector>

#include "core/common/status.h"
#include "core/field/connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/metric/metric.h"

namespace mf {

struct ScanNoise {
  double curvature = 0;          // Σ |K_v| of the input (interior vertices, radians)
  double smoothedCurvature = 0;  // the same on the smoothed copy
  double turnsPerQuad = 0;       // (curvature − smoothedCurvature) / (π/2) / quads, 0 when negative
};

ScanNoise measureScanNoise(const Mesh& mesh, const Mesh& smoothed, double quads);
// The same from the input's Geometry::angleDefect and the smoothed positions (no second mesh).
ScanNoise measureScanNoise(const Mesh& mesh, const Geometry& geometry, const std::vector<Vec3>& smoothedPositions,
                           double quads);

struct TransferredField {
  Status status;
  FrameField field;
  Connection connection;
  Metric metric;
};

// The field designed on `smoothed` (its geometry, connection, metric and field) as a field on `mesh`.
TransferredField transferFieldToInput(const Mesh& mesh, const Geometry& geometry, const Geometry& smoothedGeometry,
                                      const FrameField& smoothedField, const Connection& smoothedConnection,
                                      const Metric& smoothedMetric);

// The smoothed copy's feature edges, curves (boundary ones included: the boundary does not move),
// corners and curve curvatures, into `geometry` (the same element ids).
void replaceFeatureCurves(Geometry& geometry, const Geometry& smoothedGeometry);

}  // namespace mf
