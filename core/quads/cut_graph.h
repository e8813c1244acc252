// computeCutGraph: matchings, combing and the cut graph of a 4-fold frame field (Bommes, Zimmer,
// Kobbelt 2009, "Mixed-Integer Quadrangulation", Sec. 4): the first step of the paper's Sec. 5.1.
//
// Matching: across interior edge e (f0 → f1, geometry.h), r_e ∈ {0,1,2,3} quarter turns such that
//     F_f1 ≈ R̄_e · F_f0 · Rot(−r_e·90°)       (R̄_e = rotation(thetaBar[e]), F_t = frame columns)
// i.e. the parameterization's Jacobians J_t = F_t⁻¹ satisfy J_f1 R̄_e = Rot(r_e·90°) J_f0: exactly the
// differential of SeamlessMap's transition. r_e is chosen to minimise ‖F_f1⁻¹ R̄_e F_f0 Rot(−r) − I‖_F,
// which is invariant to the frames' size. When the field carries its own period jumps
// (FrameField::matching, from the connection it was solved in), those are used instead if they
// give no more singular vertices: across an edge where a customized metric turns its connection far
// from R̄ (tens of degrees at the border of a scale region), the Euclidean fit can pick a different r
// than the field's and add a ±1/4 pair the field has not (Fig. 8's design on fandisk: 2 edges, two
// pairs on feature curves: 34 singular vertices against the field's 30); the other way round, on
// camelhead's curvature design the field's own reading has 101 against the fit's 77, and the map
// (Euclidean, Eq. 9) fares better with the fewer cones.
// Combing: frames are re-indexed (F_t ← F_t Rot(c_t·90°)) along a dual spanning tree so that every
// tree edge has r_e = 0. Cut graph: the primal edges the tree does not cross, with dangling branches
// pruned; it passes through every singular vertex and cuts every handle, and reaches the boundary.
#pragma once
#include <vector>

#include "core/common/status.h"
#include "core/common/types.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

struct CutGraph {
  FaceData<Mat2> frame;        // combed frame per face, columns in B̄_t coordinates
  EdgeData<int> rotation;      // r_e after combing (0 on every edge the cut does not cross)
  EdgeData<bool> cut;          // interior edges of the cut graph
  VertexData<int> singularity; // Σ r_e around the vertex (CCW, oriented), mod 4, in (−2, 2]; 0 regular
};

struct CutGraphResult {
  Status status;
  CutGraph cut;
  int cancelledPairs = 0;  // cancelSingularityPairs: opposite singularity pairs removed
};

CutGraphResult computeCutGraph(const Mesh& mesh, const Geometry& geometry, const FrameField& field);

// Cancels pairs of opposite singularities (+1/4 and −1/4) closer than maxLength along the edges
// (edge lengths `edgeLength`, e.g. in grid cells). Rounding puts every singular vertex on an
// integer point, so a pair closer than a grid cell either lands on one point — collapsing the faces
// between them — or is torn a cell apart, folding its neighbourhood; a quad mesh has no use for
// such a pair (it is a regular vertex at that resolution). Along a shortest edge path a → b the
// matchings change so that the index moves with the path: crossing edge (p, q) changes the sum at
// p by −s and at q by +s (the edge is crossed in opposite directions around its two ends), so every
// inner vertex keeps its index and a's index cancels b's. Edges whose matching becomes non-zero
// join the cut. Pairs are taken closest first; vertices on a boundary or feature curve (their
// iso-lines tie them to the curve) and other singular vertices are neither ends nor inner
// vertices of a path. The frames stay as they are: the distortion of the 90° the field turns
// between the pair is left to the parameterization, spread over less than maxLength.
CutGraphResult cancelSingularityPairs(const Mesh& mesh, const Geometry& geometry, const CutGraph& cut,
                                      const EdgeData<double>& edgeLength, double maxLength);

// Σ r_e around every interior vertex (see CutGraph::singularity).
VertexData<int> singularityIndices(const Mesh& mesh, const EdgeData<int>& rotation);

// r in {0..3} minimising ‖F1⁻¹ Rbar F0 Rot(−r·90°) − I‖_F (see above).
int bestMatching(const Mat2& F0, const Mat2& F1, const Mat2& Rbar);

}  // namespace mf
