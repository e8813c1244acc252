// parameterize: the seamless integer-grid parameterization of paper Eq. 9,
//     argmin_f ∫_M ‖df · F − I‖² dA,
// with MIQ transition functions across the cut graph (Bommes et al. 2009) and greedy rounding of the
// integer unknowns: singular vertices' uv, seam translations, and the constant coordinate of every
// feature / boundary edge (so they become integer iso-lines).
//
// Unknowns are the uv of every wedge (a vertex's corners between two cut edges). Seams (written
// translation-free), iso-lines, one pinned wedge per component (the gauge) and every rounded value
// are hard linear constraints, enforced by the augmented Lagrangian: one SPD factorization of
// H + w·CᵀC per solve (symbolic analysis once: the pattern includes every integer form) and
// warm-started multiplier updates until the violation is at rounding level. Rounding is greedy
// (MIQ) and fold-aware (after Bommes, Campen, Ebke, Alliez, Kobbelt 2013, "Integer-Grid Maps for
// Reliable Quad Meshing": a map with folded faces is no integer-grid map): batches are accepted
// only when the constraints stay consistent and no new face folds, halve otherwise, and a single
// folding form is tried at its other neighbouring integer. Folded (or collapsed, uv area below
// 1e-3 of the target) faces are stiffened and re-solved (Bommes et al. 2009, Sec. 5) before and
// after rounding; whatever folds remain is reported in SeamlessMap::flippedFaces.
#pragma once
#include <optional>
#include <vector>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/cut_graph.h"
#include "core/quads/seamless_map.h"

namespace mf {

struct ParameterizeOptions {
  std::optional<long> target_quads;   // global density: about this many quads
  std::optional<double> quad_size;    // or: grid spacing h multiplying the frame (world units for a unit frame)
  long default_faces_per_quad = 5;    // neither given: #quads ≈ #faces / this (the paper's Table 1 ratio)
  int rounding_batches = 8;           // largest rounding batch = #integer conditions / this (batches halve on conflict)
  bool align_features = true;         // feature and boundary edges become integer iso-lines
  int stiffening_rounds = 6;          // re-solves with folded faces stiffened (before and after rounding)
  int max_fold_aware_solves = 200;    // solve budget of the fold-aware rounding; past it, rounding is plain greedy
};

struct ParameterizeResult {
  Status status;
  SeamlessMap map;
  double gridSpacing = 0;       // h: uv = F⁻¹ x / h
  double energy = 0;            // Eq. 9 after rounding, divided by the total area
  int integerVariables = 0;     // integer conditions imposed
  int unroundable = 0;          // integer conditions that could not be met (left continuous)
  int foldingRoundings = 0;     // roundings kept although both neighbouring integers fold faces
  int droppedIsoLines = 0;      // feature / boundary edges not made iso-lines (they would collapse a face)
  int solves = 0;
  int foldsBeforeRounding = 0;  // faces with det J <= 0 in the continuous (unrounded) solution
  double maxIntegerResidual = 0;  // largest distance of an integer condition from its integer after rounding
  double seconds = 0;
};

ParameterizeResult parameterize(const Mesh& mesh, const Geometry& geometry, const CutGraph& cut,
                                const ParameterizeOptions& options, const ProgressCallback& progress = {});

}  // namespace mf
