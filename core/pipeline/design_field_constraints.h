// designFieldConstraints: the alignment constraints of the field stage (paper Sec. 4.3: every
// direction of A_d ∪ S_d, and the feature alignment of Sec. 3.2 / Fig. 1) read from a design:
//  * directions[i]            its direction on its face;
//  * frames[i]                both directions d1, d2 (two S_d entries of a double constraint). The
//                             metric makes them g-unit at the g-angle 2kπ/N (Eq. 10), so N·arg(G d2)
//                             ≡ N·arg(G d1) (mod 2π): in the N-RoSy representation both ask for the
//                             same representative, and an N-vector field gets d1 as its vector 0 and
//                             d2 as its vector k (Sec. 5.2);
//  * angles[i]                d1 and d2 (the metric makes them meet at the g-angle 2π/N);
//  * autos.curvature          the principal directions of every face's automatic double constraint
//                             (dmin = d1, dmax = d2, orthogonal, exactly the frames the metric stage
//                             built: buildMetricConstraints' doubles with source "autos.curvature",
//                             so faces with a user frame / scale keep only the user's directions).
//                             d2 is used only when a right angle is a multiple of 2π/N (N ≡ 0 mod 4);
//                             otherwise it would ask for a different representative than d1 (for
//                             N = 6 its representative is the opposite of d1's) and only d1 is used.
//                             Weight (FieldConstraintsOptions::curvature_confidence): the directions of
//                             an isotropic target are arbitrary (umbilics, flat regions: both lengths
//                             clamp to s_max), so each gets w = min(1, ρ / ln r_max) with
//                             ρ = ½|ln λ₁ − ln λ₂| = ln(l_big/l_small) the target's anisotropy and
//                             r_max = autos.curvature_ratio_max its cap: 0 for an isotropic target,
//                             1 at the cap. Without it every direction has weight 1 (Sec. 4.3 as written).
//                             Both are multiplied by curvature_weight (default kDefaultCurvatureWeight):
//                             automatic directions are estimates, not the user's intent, so with
//                             w_a = 10³ they act with w_a·w ≈ 1, the size of one edge's smoothness
//                             weight ℓ/ℓ* ≈ √3, instead of overriding smoothness like a user
//                             constraint. Measured (bench_connection, N = 4, curvature metric): at 10⁻³
//                             rockerarm has 61 singularities and a p50/p90 g-angle error to the
//                             principal directions of 1.0°/3.5° (weight 1: 143 and 0.4°/1.2°; no
//                             directions: 44 and 7.3°/34°), fandisk 34 and 0.5°/2.4° (38 and
//                             0.3°/2.1°; 34 and 20°/39°). Constraints of weight 0 are left out;
//  * curves[i]                the chord between consecutive points, on the faces of both points
//                             (the field stage's part of A_c; the metric stage adds the rest);
//  * autos.features           the tangent of every sharp feature curve edge on both faces along it
//                             (curve orientation, so odd N sees a consistent direction).
// Each 3D direction is projected onto the face plane and expressed in B̄_t (DESIGN.md: designs hold
// world vectors); the field stage expresses it in B_t as G_t d (Sec. 4.3). Boundary alignment
// (autos.boundary) is FieldOptions::align_boundary instead.
// Invalid: a face id out of range, a non-finite direction, or one (nearly) normal to its face
// (its in-plane part below kMinInPlaneFraction of its length), named by its design path; with
// autos.curvature, whatever buildMetricConstraints refuses.
#pragma once
#include <vector>

#include "core/common/status.h"
#include "core/design/design.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

// A direction within ~0.06° of the face normal has no meaningful in-plane part.
constexpr double kMinInPlaneFraction = 1e-3;

// Weight of the automatic curvature directions relative to a user direction (see above).
constexpr double kDefaultCurvatureWeight = 1e-3;

struct FieldConstraintsOptions {
  bool curvature_confidence = true;  // weight autos.curvature directions by their target's anisotropy (see above)
  double curvature_weight = kDefaultCurvatureWeight;  // factor on every autos.curvature direction's weight (>= 0)
};

struct FieldConstraintsResult {
  Status status;
  std::vector<DirectionConstraint> constraints;
  int curvatureConstraints = 0;      // how many of them come from autos.curvature
};

FieldConstraintsResult designFieldConstraints(const Mesh& mesh, const Geometry& geometry, const Design& design,
                                              const FieldConstraintsOptions& options = {});

// Whether a second direction at `angle` (radians, in g) from the first asks for the same N-RoSy
// representative: N·angle ≡ 0 (mod 2π), to within kSameRepresentativeTol.
bool sameRepresentative(double angle, int N);
constexpr double kSameRepresentativeTol = 1e-9;

}  // namespace mf
