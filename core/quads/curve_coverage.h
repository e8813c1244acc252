// measureCurveCoverage: are the input's feature and boundary curves on quad edges (issue 6:
// "boundaries and features preserved")? Measured on the output alone, independently of how the
// extraction or a repair made it, so a curve lost anywhere (a repair patch filled across a
// feature, an iso-line the parameterization dropped) is found and named.
//
// Quad vertices lying on a curve edge (within 1e-7 of the bbox diagonal: vertices are interpolated
// from barycentric coordinates, so their distance to an edge they lie on is round-off, far below
// that, and any quad edge is far longer) are ordered along the curve; one within that distance of a
// curve vertex is at it, so that the builds' different round-off counts the same edges into a
// gap. Each pair that follows each other along the curve must be joined by a quad edge that
// follows it (the curve's vertices between them within a quarter of its length of the segment); a
// pair that is not is a gap. A
// closed curve needs 3 quad vertices on it, an open one 2; with fewer the whole curve is a gap. An
// open curve's end where another curve ends too (a corner, a junction) or on the boundary is an
// integer point of the grid, so a quad vertex must be there; the stretch up to the first on-curve
// quad vertex is a gap otherwise. A dangling end (a crease fading out in a smooth region) is not
// checked. Edges and faces are the mesh's the quads were extracted on (quadrangulate's; runPipeline
// maps the faces to the input when that was a refinement).
#pragma once
#include <cstddef>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/extract_quads.h"
#include "core/quads/parameterize.h"

namespace mf {

// One gap as a stretch of its curve, for snapQuadsToCurves (snap_to_curves.h): from arc parameter
// fromArc to toArc (edge index + fraction along the curve's halfedges; toArc may pass the end of a
// closed curve, wrapping around), between the quad vertices on the curve there (-1: none, the
// stretch starts or ends at the curve's own end vertex, which `anchored` says must be a quad vertex).
struct CurveGapStretch {
  int curve = -1;
  double fromArc = 0, toArc = 0;
  int quadFrom = -1, quadTo = -1;
  bool anchoredFrom = false, anchoredTo = false;
};

struct CurveCoverage {
  std::size_t curves = 0;          // the input's feature and boundary curves (geometry.curves)
  std::size_t curvesWithGaps = 0;  // curves with at least one gap
  std::size_t gaps = 0;            // stretches of curve not on quad edges (the four kinds above)
  std::size_t gapEdges = 0;        // curve edges inside those stretches (touched by them)
  // Why, per gap (its edges counted under one cause): the parameterization did not make an edge of it
  // an iso-line (curveEdgeState: freed because pinning it folded the map, or dropped because it would
  // collapse a face; for a gap at a curve's end also an edge of another curve there), else a repair
  // patch borders the gap, else the grid itself (a corner without a grid point, a quad edge cutting across).
  std::size_t gapEdgesFreed = 0, gapEdgesDropped = 0, gapEdgesInRepairs = 0, gapEdgesOther = 0;
  double length = 0;               // the curves' length (sum of their edges)
  double gapLength = 0;            // the gap edges' length
  std::vector<int> faces;          // input faces along the gaps (both sides of every gap edge), in the order found
  std::vector<std::vector<Vec3>> polylines;  // per gap, the curve's vertices along it (what a viewer draws: on a CAD
                                             // mesh the faces beside a curve are slivers far wider than the gap)
  std::vector<CurveGapStretch> stretches;    // the gaps as stretches (a whole open curve: one or two; a whole
                                             // closed curve: none)
  std::vector<char> quadVertexOnCurve;       // per quad vertex: lies on a curve edge

  double gapLengthPct() const { return length > 0 ? 100 * gapLength / length : 0.0; }
};

CurveCoverage measureCurveCoverage(const Mesh& mesh, const Geometry& geometry, const QuadMesh& quads,
                                   const std::vector<char>& curveEdgeState = {});

}  // namespace mf
