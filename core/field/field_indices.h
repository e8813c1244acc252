// fieldIndices: the index of an N-RoSy field at every vertex, in units of 1/N (paper Sec. 4.3's
// singularities; discrete indices as in Crane, Desbrun, Schröder 2010, "Trivial Connections on
// Discrete Surfaces", Sec. 2, and Knöppel et al. 2013, Sec. 5).
//
// Let φ_t = N α_t (the representative angle in the field basis) and, for an interior edge e with
// faces f0 = face(h(e,0)), f1 = face(h(e,1)), the field jump d_e = wrap(φ_f1 − φ_f0 − N angle_e)
// ∈ (−π, π]. Crossing e from f1 to f0 gives −d_e (stored once per edge, so the jumps cancel
// exactly between the two endpoints of e).
//
//  * Interior vertex v, faces in counter-clockwise order, s = ±1 the crossing direction:
//        index_v = ( Σ_cyc s·d_e + N K_v ) / 2π,
//        K_v = angleDefect_v + Σ_cyc s (angle_e − thetaBar_e)      (the connection's curvature)
//  * Boundary vertex v (the fan from the face t0 of the outgoing boundary edge v→w0 to the face
//    t_last of the incoming boundary edge w_k→v, both taken on the interior side, surface on the
//    left): the index relative to the boundary tangent. With T_e the boundary edge's direction in
//    its face, β_e = wrap(φ_t − N arg(toBasis_t T_e)) ∈ (−π, π] the field's misalignment with
//    the boundary (0 when aligned) and ρ_t(T) = wrap(arg(toBasis_t T) − arg T) (0 for Euclidean):
//        index_v = ( Σ_fan s·d_e + β_out − β_in + N K_v ) / 2π,
//        K_v = angleDefect_v (the boundary turning π − Σ angles) + Σ_fan s (angle_e − thetaBar_e)
//              + ρ_t0(T_out) − ρ_tlast(T_in).
//    A boundary-aligned field has β ≈ 0, so its boundary index is N·turning/2π: on a flat square
//    each corner (turning π/2) has index N/4 (= 1 for a cross field: a quarter turn) and straight
//    boundary vertices 0.
// Every index is an integer by construction (checked to within kIndexTolerance, else Internal), and
// Σ_v index_v = N χ exactly for every field, aligned or not: the d_e cancel per edge, β_out − β_in
// telescopes along each boundary loop, and Σ K_v = 2πχ (Gauss–Bonnet; the metric corrections cancel
// per edge). For a field that is not aligned to the boundary, a boundary vertex gets ±1 where the
// misalignment β passes ±π.
#pragma once
#include <vector>

#include "core/common/status.h"
#include "core/field/connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

// How far (in units of 1/N) a computed index may be from an integer before it is a bug.
constexpr double kIndexTolerance = 1e-6;

struct FieldIndicesResult {
  Status status;
  VertexData<int> index;                   // #V, units of 1/N
  std::vector<Singularity> singularities;  // vertices with index ≠ 0, by vertex id
  long indexSum = 0;                       // Σ index = N χ
};

// alpha: #F angles α_t in the field basis of `connection`.
FieldIndicesResult fieldIndices(const Mesh& mesh, const Geometry& geometry, const Connection& connection,
                                const FaceData<double>& alpha, int symmetry);

}  // namespace mf
