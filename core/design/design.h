// Design: what the user asks for, as read from a design file (format "metricframe-design",
// version 1; schema/design.schema.json). Plain data: every stage reads it, none changes it.
// Directions are 3D world vectors (projected onto the face plane when used).
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/common/types.h"

namespace mf {

struct DesignParameters {
  double lambda_star = 0.95;   // λ*: smoothness balance (covariant vs Laplacian), paper default
  double omega_c = 0;          // ω_c: geodesic-curvature enforcement, λ = (1 − ω_c/100) λ*
  double w_s = 0.01;           // uniform scaling weight
  double w_d = 0.01;           // directional length / angle weight
  double w_c = 0.01;           // curve constraint weight
  double w_perp = 0;           // curve faces' d ⟂_g n (App. B's premise; MetricConstraints::w_perp), 0: off
  double w_a = 1e3;            // field alignment weight (Sec. 4.3)
  int symmetry = 4;            // N of the N-RoSy / N-vector field
  double feature_angle_deg = 45;  // dihedral threshold for feature edges
  double feature_min_length_rel = 0.05;  // drop feature chains on creases shorter than this × bbox diagonal (0: keep all; the crease rule, feature_curves.h); = GeometryOptions'
  std::optional<long> target_quads;  // quad density: number of quads, or
  std::optional<double> quad_size;   // target edge length (world units)
};

struct AutoConstraints {
  bool curvature = false;      // principal-curvature double constraints on every face
  double curvature_ratio_max = 5;   // clamp of |kmax|/|kmin|-derived length ratio
  double curvature_radius_rel = 0.02;  // curvature tensor over a geodesic ball of this × bbox diagonal (0: one ring; curvature_tensor.h)
  double curvature_ratio_min = 1.5;    // length ratios up to this are noise, soft-thresholded to 1 (1: keep all; metric_constraints.h)
  bool features = false;       // align to feature curves (A_c with r = κ) and size them (Eq. 4)
  bool boundary = false;       // same for boundary curves
  bool feature_sizing = false; // Eq. 4 lengths along features / boundaries
  double epsilon_rel = 1e-4;   // ε = epsilon_rel · bbox diagonal (Eq. 4)
  std::optional<double> s_min, s_max;  // clamp of sizes (world units); default from bbox
};

struct ScaleConstraint {          // S_s: g_t = I / s² on these faces (Eq. 2)
  std::vector<int> faces;
  double s = 1;
};

struct DirectionPrimitive {       // A_d (no length) or S_d (with length): one direction on a face
  int face = -1;
  Vec3 direction{1, 0, 0};
  std::optional<double> length;
};

struct AnglePrimitive {           // two directions on one face: d1ᵀ g d2 = 0 (Eq. 1) or Eq. 10's angle
  int face = -1;
  Vec3 d1{1, 0, 0}, d2{0, 1, 0};
};

struct FramePrimitive {           // double constraint (Eq. 5 / Eq. 10): two directions with lengths
  int face = -1;
  Vec3 d1{1, 0, 0}, d2{0, 1, 0};
  double l1 = 1, l2 = 1;
  int k = 1;                      // Eq. 10: angle 2kπ/N between the two vectors (k = N/4 → orthogonal for N = 4)
};

struct SurfacePoint {
  int face = -1;
  std::array<double, 3> bary{1.0 / 3, 1.0 / 3, 1.0 / 3};  // weights of the face's vertices in OpenMesh fv_range order (= the browser's index buffer)
};

struct CurvePrimitive {           // user-drawn curve: A_c on the strip of faces along it
  std::vector<SurfacePoint> points;
  std::optional<double> rate;     // r; default: the curve's geodesic curvature κ
  std::optional<double> length;   // optional tangential length
  bool cut_smoothness = false;    // treat like a feature: cut E_s across it
};

struct Design {
  DesignParameters params;
  AutoConstraints autos;
  std::vector<ScaleConstraint> scales;
  std::vector<DirectionPrimitive> directions;
  std::vector<AnglePrimitive> angles;
  std::vector<FramePrimitive> frames;
  std::vector<CurvePrimitive> curves;
};


// Field-by-field equality (exact on doubles): parseDesign(designToJson(d)).design == d.
inline bool operator==(const DesignParameters& a, const DesignParameters& b) {
  return a.lambda_star == b.lambda_star && a.omega_c == b.omega_c && a.w_s == b.w_s && a.w_d == b.w_d &&
         a.w_c == b.w_c && a.w_perp == b.w_perp && a.w_a == b.w_a && a.symmetry == b.symmetry &&
         a.feature_angle_deg == b.feature_angle_deg && a.feature_min_length_rel == b.feature_min_length_rel &&
         a.target_quads == b.target_quads &&
         a.quad_size == b.quad_size;
}
inline bool operator==(const AutoConstraints& a, const AutoConstraints& b) {
  return a.curvature == b.curvature && a.curvature_ratio_max == b.curvature_ratio_max &&
         a.curvature_radius_rel == b.curvature_radius_rel && a.curvature_ratio_min == b.curvature_ratio_min &&
         a.features == b.features && a.boundary == b.boundary && a.feature_sizing == b.feature_sizing &&
         a.epsilon_rel == b.epsilon_rel && a.s_min == b.s_min && a.s_max == b.s_max;
}
inline bool operator==(const ScaleConstraint& a, const ScaleConstraint& b) { return a.faces == b.faces && a.s == b.s; }
inline bool operator==(const DirectionPrimitive& a, const DirectionPrimitive& b) {
  return a.face == b.face && a.direction == b.direction && a.length == b.length;
}
inline bool operator==(const AnglePrimitive& a, const AnglePrimitive& b) {
  return a.face == b.face && a.d1 == b.d1 && a.d2 == b.d2;
}
inline bool operator==(const FramePrimitive& a, const FramePrimitive& b) {
  return a.face == b.face && a.d1 == b.d1 && a.d2 == b.d2 && a.l1 == b.l1 && a.l2 == b.l2 && a.k == b.k;
}
inline bool operator==(const SurfacePoint& a, const SurfacePoint& b) { return a.face == b.face && a.bary == b.bary; }
inline bool operator==(const CurvePrimitive& a, const CurvePrimitive& b) {
  return a.points == b.points && a.rate == b.rate && a.length == b.length && a.cut_smoothness == b.cut_smoothness;
}
inline bool operator==(const Design& a, const Design& b) {
  return a.params == b.params && a.autos == b.autos && a.scales == b.scales && a.directions == b.directions &&
         a.angles == b.angles && a.frames == b.frames && a.curves == b.curves;
}
inline bool operator!=(const Design& a, const Design& b) { return !(a == b); }

}  // namespace mf
