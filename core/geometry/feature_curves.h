// computeFeatureCurves: sharp feature edges and boundary edges chained into oriented polylines,
// with corners and the discrete geodesic curvature of each curve. Called by computeGeometry();
// reads only the per-face / per-edge quantities computeGeometry() has filled before it
// (dihedral, boundary, length, cornerAngle). The curves feed the paper's feature alignment and
// the curve constraint A_c (Sec. 3.2, App. B: the rate r defaults to the curve's κ) and the
// feature sizing of Eq. 4.
//
// Discretization.
//  * Curve edges: boundary edges, plus (options.detect_features) interior edges with
//    |dihedral| > feature_angle_deg that survive the crease rule. Why a rule: on a scan the
//    dihedral test fires on noise (skull: 170 connected pieces, 161 of them 1–3 edges long;
//    dragon: 4,913 sharp edges in networks up to 1.3 diagonals long whose pieces between
//    junctions have a median length of 0.7 % of the diagonal), while a real crease is long and
//    smooth (cube: 12 chains of 0.58 diagonals; fandisk: 695 edges, its shortest chain between
//    two corners 3.2 %). The fragments would become curve constraints (A_c), cut the smoothness
//    energy and pin quad iso-lines. The rule, with L = feature_min_length_rel · bboxDiagonal:
//      - chains: the sharp edges split at their corners (feature degree ≠ 2, or a turn above
//        corner_angle_deg, as for curves below; boundary edges take no part);
//      - creases: at a corner where several chains meet, the two that continue each other most
//        straightly (turn ≤ corner_angle_deg, the same dihedral sign) are joined, then the next
//        pair; a crease is a maximal sequence of joined chains, its length their sum;
//      - a chain is kept when its crease is at least L long, or when both its ends meet a crease
//        at least L long (a short edge between two long creases: fandisk's step edges, 3–4 %);
//      - the threshold rises in 4 steps to L, each repeated until nothing changes: the shortest
//        spurs go first, so a crease that noise spurs split into pieces is rejoined before it is
//        judged (a spur dropped leaves its corner of degree 2, and the two pieces become one).
//    The default 0.05 keeps every feature of cube and fandisk, drops every skull fragment and
//    leaves dragon 698 of its 4,913 sharp edges (its longest scale rims, smooth arcs of 8–20 %
//    of the diagonal, which no length rule tells from a real crease). 0 keeps every sharp edge.
//    Known limit: a crease that the dihedral test sees only as sparse dashes (the softened rims
//    of rockerarm's pins at 45°, 1–5 edges with gaps of many weaker edges) is dropped with the
//    noise; bridging gaps of up to 6 weaker edges (> ½ feature_angle_deg, turns ≤ 30°) found only
//    14 bridges there, and a hysteresis (weak edges joined to sharp ones) at 25° gave rockerarm
//    145 edges but bunny 503 and dragon 2,194, so neither is applied. Lower the feature angle or
//    the option for such a part.
//    Then the twin rule (also only when feature_min_length_rel > 0): a chain between corners that
//    lies along another sharing a corner with it, every vertex within 5 % of its own length of
//    that chain, is dropped; of two that lie along each other (the same two corners) the shorter
//    stays. Why: a slit filled with sliver triangles makes every edge of the slivers sharp, so one
//    crease comes out as two or three chains a hair apart, split into pieces of 1–2 edges at every
//    vertex where they touch (camelhead's mouth: 14 curves, twins 0.02–0.04 % of the diagonal
//    apart, 1–2 % of their length). No quad mesh holds both twins (the strip between them is far
//    narrower than a cell), and their pieces are shorter than a cell: the parameterization had to
//    drop them all. With the rule the mouth is one curve of 8 edges and two 1-edge spurs are gone.
//    Only camelhead's curves change among the shared meshes; a strip as wide as a third of its
//    length keeps both its creases.
//  * Corners: vertices where a number ≠ 2 of curve edges meet, or where the two curve edges turn
//    by more than corner_angle_deg in space (turn = π − angle between the two edges at the vertex).
//  * Curves: maximal chains of curve edges between corners; a chain without corner is a closed loop
//    (FeatureCurve::closed). Boundary chains use the interior halfedges (surface on the left);
//    feature chains are oriented from their start corner (loops: from their lowest edge index).
//  * Geodesic curvature seen from face(h). At a curve vertex v between incoming curve halfedge
//    h_in and outgoing h_out, the turning on the left side is
//        τ_left(v) = π − Σ (corner angles at v of the faces swept counter-clockwise from h_out to
//                           opposite(h_in))
//    (the discrete geodesic curvature of a polyline in a polyhedral surface: the exterior angle
//    measured inside the surface on that side; for the boundary of a flat polygon it is the
//    polygon's exterior angle). The curvature density there is κ(v) = τ(v) / ((|h_in|+|h_out|)/2).
//    A curve halfedge gets the mean of κ at its two endpoints on its own left side (the opposite
//    halfedge, reversed, gets the right side's values); endpoints at corners carry no value and
//    are skipped; a single edge between two corners gets 0 (no information: straight segment).
//    For a circle of radius R sampled by N equal chords this gives exactly
//    (2π/N) / (2R sin(π/N)) = (1/R)·(π/N)/sin(π/N) = (1/R)(1 + (π/N)²/6 + O(N⁻⁴)).
#pragma once
#include <vector>

#include "core/common/status.h"
#include "core/common/types.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

struct FeatureCurvesResult {
  Status status;
  EdgeData<bool> feature;              // #E: sharp interior edge
  VertexData<bool> corner;             // #V: curve endpoint or sharp turn
  HalfedgeData<double> curveKappa;     // #H: see Geometry::curveKappa (NaN off curves)
  std::vector<FeatureCurve> curves;
};

// `geometry` must hold dihedral, boundary, length and cornerAngle for `mesh`.
FeatureCurvesResult computeFeatureCurves(const Mesh& mesh, const Geometry& geometry,
                                         const GeometryOptions& options);

}  // namespace mf
