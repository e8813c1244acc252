// designFieldConstraints: the alignment constraints of the field stage (paper Sec. 4.3: A_d ∪ S_d
// directions, and the feature alignment of Sec. 3.2 / Fig. 1) read from a design:
//  * directions[i]            its direction on its face;
//  * frames[i], angles[i]     their first direction d1 on their face (the metric makes d2 follow);
//  * curves[i]                the chord between consecutive points, on the faces of both points
//                             (the field stage's part of A_c; the metric stage adds the rest);
//  * autos.features           the tangent of every sharp feature curve edge on both faces along it
//                             (curve orientation, so odd N sees a consistent direction).
// Each 3D direction is projected onto the face plane and expressed in B̄_t (DESIGN.md: designs hold
// world vectors). Boundary alignment (autos.boundary) is FieldOptions::align_boundary instead.
// Invalid: a face id out of range, a non-finite direction, or one (nearly) normal to its face
// (its in-plane part below kMinInPlaneFraction of its length), named by its design path.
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

struct FieldConstraintsResult {
  Status status;
  std::vector<DirectionConstraint> constraints;
};

FieldConstraintsResult designFieldConstraints(const Mesh& mesh, const Geometry& geometry, const Design& design);

}  // namespace mf
