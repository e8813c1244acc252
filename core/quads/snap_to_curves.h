// snapQuadsToCurves: after extraction and repair, bring the quads back onto the feature curves
// they left (issue 6: "features preserved"). Where the parameterization freed or dropped a curve's
// iso-line (pinning it folded the map) or a repair patch borders it, the quads still run beside
// the curve, within a fraction of a cell: a line of quad edges follows it, off to one side. This
// stage moves that line onto the curve.
//
// For each gap of measureCurveCoverage (a stretch of a feature curve between two quad vertices on
// it, or up to a curve end: a corner or junction, which must be a quad vertex, or a dangling end of a
// crease fading out, which need not):
//   1. the ends: the quad vertices on the curve there, or else the nearest quad vertex not on a
//      curve, within end_cells cells of the curve's end, moved onto that end (at a dangling end, to
//      its closest point on the curve);
//   2. the path: the cheapest chain of quad edges between the two ends through quad vertices within
//      corridor_cells cells of the stretch and on no curve, never turning inside a quad (two
//      consecutive edges of one quad would flatten it onto the curve); each edge costs its length
//      times 1 + its ends' mean distance to the stretch in cells. Where the curve runs across the
//      grid (a staircase: the grid line beside it drifts out of the corridor) there is no such path;
//      then from each end the path to the vertex it reaches farthest along the stretch, at least a
//      cell along and half a cell short of the other end (or of the first such path's end), so only
//      the step is left a gap;
//   3. the move: each inner vertex of the path to its closest point on the stretch (the grid line
//      moves sideways onto the curve), or, where those points would not follow each other along the
//      stretch, to the same fraction of its length as along the path;
//   4. the check: every quad with a moved vertex keeps a scaled Jacobian of at least
//      min_scaled_jacobian, or of the lowest among the quads at the path's vertices before the move
//      if that was lower (the mesh's minimum never drops below min(min_scaled_jacobian, its own));
//      else the stretch is left as it was.
// A cell is the mean length of the quad edges at the path's ends. The gaps are measured again after
// each round, up to `rounds` (a stretch closed in one round can give another its end). Boundary
// curves: their quad vertices are the quad mesh's boundary, which the extraction already places on
// them, so only their corners are left to the snap: a corner the quads cut across (no quad vertex
// there) takes the quad vertex beside it on the boundary, the nearer of the two, when it is within
// end_cells cells along the boundary and at no corner of its own; it slides along the boundary onto
// the corner, under the check of step 4 (hele_shaw's finger tips, camelhead's neck). A moved vertex's
// source face becomes one beside the curve edge it now lies on; the report's coverage, quality and
// Hausdorff distance are measured on the snapped mesh.
//
// Measured (CLI, --auto curvature,features,boundary, default density; curve gap edges before →
// after): bob_small 20 → 6 (its 1–3-edge creases, most with dangling ends), spot 6 → 0, bunny 13 → 0,
// fandisk 53 → 35 (7.7 → 5.1 % of the curves' length; 13 of the 18 from staircases cut down to
// their step), cat_head 15 → 7, dragon 13 → 10, plate_holes 217 → 113 (hole rims the quads cut
// across at a corner now an octagon of quad edges), camelhead 3 → 0 and hele_shaw 4 → 0 (boundary
// corners). Quad counts and irregular vertices are the same, minimum scaled Jacobians the same or
// higher (bob_small 0.26 → 0.40). Straightening a path's turns instead, by collapsing the quad it
// turns in, closed one more stretch on fandisk only (each collapse folds the next quad along a
// diagonal run onto the curve) and adds irregular vertices, so it was not kept.
#pragma once
#include <cstddef>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/curve_coverage.h"
#include "core/quads/extract_quads.h"

namespace mf {

struct SnapToCurvesOptions {
  double corridor_cells = 0.75;
  double end_cells = 0.71;      // √2/2: every point of a square cell is that close to one of its corners
  double min_scaled_jacobian = 0.3;
  int rounds = 3;
};

struct SnapToCurvesResult {
  std::size_t stretches = 0;       // paths moved onto a curve: each closes a gap, or one end of a staircase
  std::size_t vertices = 0;        // quad vertices moved
  double maxMoveCells = 0;         // the largest move, in cells
};

// `coverage`: measureCurveCoverage of the quads as they are returned (curveEdgeState gives its causes).
SnapToCurvesResult snapQuadsToCurves(const Mesh& mesh, const Geometry& geometry, QuadMesh& quads,
                                     const std::vector<char>& curveEdgeState, CurveCoverage& coverage,
                                     const SnapToCurvesOptions& options = {});

}  // namespace mf
