// computeFeatureCurves: sharp feature edges and boundary edges chained into oriented polylines,
// with corners and the discrete geodesic curvature of each curve. Called by computeGeometry();
// reads only the per-face / per-edge quantities computeGeometry() has filled before it
// (dihedral, boundary, length, cornerAngle). The curves feed the paper's feature alignment and
// the curve constraint A_c (Sec. 3.2, App. B: the rate r defaults to the curve's κ) and the
// feature sizing of Eq. 4.
//
// Discretization.
//  * Curve edges: boundary edges, plus (options.detect_features) interior edges with
//    |dihedral| > feature_angle_deg that belong to a long enough chain: the feature edges are
//    grouped into connected components (edges sharing a vertex; boundary edges take no part), and
//    a component whose total length is below feature_min_length_rel · bboxDiagonal is dropped.
//    Why: on a scan the dihedral test fires on noise, in short isolated fragments (skull: 170
//    components, 161 of them 1–3 edges long, the longest 3.8 % of the diagonal; igea: the longest
//    7 %), while a real crease is a long chain (cube: one component of 12 edges, 6.9 diagonals;
//    fandisk: one of 695 edges, 9 diagonals). The fragments would become curve constraints (A_c)
//    and cut the smoothness energy, and pin quad iso-lines. The default 0.05 (a chain must run a
//    twentieth of the model) keeps every feature of cube and fandisk and drops every skull
//    fragment; 0 keeps every sharp edge (the project's behaviour before the option). The price:
//    a real crease that the dihedral test sees only in short pieces (the softened rims of
//    rockerarm's pins, dashes of 1–5 edges at 45°) is dropped with the noise; lower the
//    feature angle or the option to keep it.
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
