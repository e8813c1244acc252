// buildMetricConstraints: design primitives → frame constraints (paper Sec. 2.2) → per-face metric
// constraints (Sec. 3.1), in the form optimizeMetric (Sec. 3.3) minimizes.
//
// What becomes what (directions are 3D world vectors, projected onto the face plane and expressed in
// B̄_t = (e1, e2); a direction (anti)parallel to the face normal is refused):
//   ScaleConstraint (t, s)                  → S_s: 𝔤_t = ln(I / s²)                            (Eq. 2)
//   FramePrimitive (t, d1, l1, d2, l2, k)   → double constraint, linear log form
//                                             𝔤_t = ln(F⁻ᵀ C F⁻¹), F = (l1 d1, l2 d2),
//                                             C = [[1, cos 2kπ/N], [cos 2kπ/N, 1]]   (Eq. 5 / Eq. 10)
//   two DirectionPrimitives on t, both with lengths → same double constraint with k = 1
//   two DirectionPrimitives, not both with lengths  → angle constraint (t, d1, d2, cos 2π/N) plus a
//                                             single length for the one that has a length    (Eq. 1)
//   one DirectionPrimitive with a length    → single length dᵀ g d = 1/l²                      (Eq. 3)
//   one DirectionPrimitive without length   → nothing here (alignment only: the field stage's A_d)
//   AnglePrimitive (t, d1, d2)              → angle constraint with cos 2π/N (orthogonal for N = 4)
//   Feature / boundary curves (Geometry::curves, autos.features / autos.boundary)
//                                           → A_c (t, d, n, r = κ, t_n) on both sides of a feature
//                                             and on the inner side of a boundary           (Eq. 6)
//   autos.feature_sizing                    → single lengths along those curves (along every curve
//                                             when neither features nor boundary is on), Eq. 4:
//                                             l = 2√(ε(2/|κ| − ε)), ε = epsilon_rel · bbox diagonal,
//                                             κ the curve's curvature in space over the chord's arc,
//                                             the same on both sides (SizingCurvature; the .cpp's
//                                             chordCurvature says why and what it measured)
//   autos.curvature                         → double constraint on every face without a user one:
//                                             F = (l_min dmin, l_max dmax), l_i = 1/|k_i| clamped
//                                             to [s_min, s_max], then l_big/l_small ≤ curvature_ratio_max
//                                             (the larger length is shortened), then the ratio's
//                                             soft threshold: ρ = ln(l_big/l_small) ≤ ρ_max =
//                                             ln curvature_ratio_max becomes
//                                             ρ_max·max(0, ρ − ρ₀)/(ρ_max − ρ₀), ρ₀ = ln
//                                             curvature_ratio_min, at the same area l_min·l_max
//                                             (0 when ρ₀ ≥ ρ_max). Why: a scan's noise makes every estimated
//                                             curvature tensor anisotropic by an amount of the
//                                             order of the noise (a noisy sphere gives ρ ≈ 0.3–1.4
//                                             where the truth is 0), with directions that are noise
//                                             too; shrinking ρ toward 0 by a fixed amount (soft
//                                             thresholding, Donoho & Johnstone 1994) turns those
//                                             constraints into pure sizes (Eq. 2-like, no
//                                             direction) and keeps clear anisotropy (cylinders,
//                                             ridges at the cap ρ_max stay exactly there), with no
//                                             jump at the threshold. Default 1.5: on a noisy
//                                             sphere (tests/core/pipeline/auto_noise_test.cpp)
//                                             it takes the field from 186 singularities to the 8
//                                             a sphere needs. curvature_ratio_min = 1 keeps every
//                                             ratio (the behaviour before it).
//                                             The tensor itself is averaged over a geodesic ball
//                                             (autos.curvature_radius_rel, curvature_tensor.h).
//   CurvePrimitive (points, rate, length)   → A_c on the faces holding its points (see below)
//
// User curves: the points are expected one per face the curve crosses, in order (the web tool
// samples them so); consecutive points in non-adjacent faces leave the faces between them
// unconstrained (no tracing). Tangent at point i: (p_{i+1} − p_{i−1}) projected onto face t; n is the
// left normal (n = normal × d); r defaults to the discrete geodesic curvature of the polyline,
// κ_i = (signed turning angle at i, in the face plane, positive to the left) / (mean length of the
// two segments), 0 at open ends. cut_smoothness cuts, for each strip face, the edge to the neighbour
// on the right (−n side), which then carries the tangential continuity term.
//
// Sizes: s_min / s_max default to kDefaultSMinRel / kDefaultSMaxRel times the bbox diagonal.
//
// Conflicts refused with InvalidInput naming the face and both primitives: two fully determining
// primitives (scales, frames, direction pairs with lengths) with different targets on one face;
// more than two DirectionPrimitives on one face. Automatic constraints yield to user ones on the
// same face instead (a user frame / scale replaces the curvature constraint there).
#pragma once
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/common/types.h"
#include "core/design/design.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

// Default size clamps of the automatic constraints, relative to the bbox diagonal: 0.2 % (finer
// than any quad size the tool targets by default) and 5 % (a flat region gets this size).
constexpr double kDefaultSMinRel = 0.002;
constexpr double kDefaultSMaxRel = 0.05;

// Which curvature κ Eq. 4's feature sizing reads (see sizingCurvature in the .cpp for the measurements).
enum class SizingCurvature {
  Chord,         // curvature of the curve in space over the arc of the chord it sizes (default)
  SideGeodesic,  // Geometry::curveKappa: the geodesic curvature on each side, one joint's turning (before)
};

struct MetricConstraintOptions {
  bool cut_features = true;       // Geometry::feature edges cut the smoothness energy (Sec. 3.2)
  int symmetry = 0;               // N for Eq. 10's angles; 0: take design.params.symmetry
  SizingCurvature sizing_curvature = SizingCurvature::Chord;
};

// S_s: g_t = I / s² (Eq. 2). `source` names the primitive, e.g. "scales[2]".
struct ScaleTarget {
  int face = -1;
  double s = 1;
  std::string source;
};

// Double constraint in linear log form: 𝔤_t = logG (Eq. 5 / Eq. 10 via 𝔤 = ln(F⁻ᵀ C F⁻¹)).
struct LogTarget {
  int face = -1;
  Mat2 logG = Mat2::Zero();
  Mat2 F = Mat2::Identity();     // the frame (columns l1 d1, l2 d2) it came from, for diagnostics
  double cosAngle = 0;           // cos 2kπ/N of C
  std::string source;
};

// Single directional length dᵀ g d = 1/l² (Eq. 3), d unit in B̄_t coordinates.
struct LengthConstraint {
  int face = -1;
  Vec2 d{1, 0};
  double l = 1;
  std::string source;
};

// Angle constraint: the g-angle between d1 and d2 has cosine cosAngle (Eq. 1 for cosAngle = 0).
struct AngleConstraint {
  int face = -1;
  Vec2 d1{1, 0}, d2{0, 1};
  double cosAngle = 0;
  std::string source;
};

// Curve constraint (t, d, n, r) ∈ A_c (Eq. 6) with its discretization (DESIGN.md):
//   ½ ∇̄_n ln(dᵀ g d) = r by a finite difference from `face` to faceN (the neighbour n points into),
//   at unfolded distance hN along n; and continuity of ln(dᵀ g d) with faceAcross (−1: none).
struct CurveConstraint {
  int face = -1;
  Vec2 d{1, 0}, n{0, 1};
  double r = 0;
  int faceN = -1;       // −1: no neighbour within 60° of n, the finite-difference part is dropped
  int edgeN = -1;       // edge between face and faceN
  double hN = 0;        // > 0
  int faceAcross = -1;  // face on the other side of the curve, −1 for a boundary
  int edgeAcross = -1;
  std::string source;
};

// How a single length dᵀ g d = 1/l² (Eq. 3) is penalized (optimize_metric.h's E_Sd term):
//  - Log (default): r = ½ (ln dᵀe^𝔤d − ln(1/l²)), the log-based form of Sec. 3.3's "consistent use of
//    log-based constraints". The paper's cosine-law P (Eq. 7) exists to apply ln only to positive
//    values — needed for angles (c = 0), not here, where c = 1/l² > 0. With d1 = d2 = d P reduces
//    to ln(2Q/(Q + c)) (Q = dᵀe^𝔤d), which agrees with r to first order at its zero (P = u/2 − u²/8
//    + …, u = ln Q/c) but is bounded by ln 2 on the side where the metric is too large: a length
//    that the surroundings pull 3.7× too short (Q/c = 14, fandisk's straight feature edges next to
//    curved ones) is pulled back by dP/du = c/(Q + c) = 0.07 instead of ½, and P is concave there,
//    so Newton's matrix is indefinite and the steps creep. Measured on fandisk, features + Eq. 4
//    sizing (SizingCurvature::Chord): CosineLaw 50 iterations, not converged (energy still falling
//    by 1e-6 per step), S_δ 25.5 %, 8.3 s CPU; Log converged in 18, S_δ 25.9 %, 5.1 s.
//  - CosineLaw: P(d, d, 1/l², 𝔤) of Eq. 7 as written (the behaviour before).
enum class LengthPenalty { Log, CosineLaw };

struct MetricConstraints {
  std::vector<ScaleTarget> scales;
  std::vector<LogTarget> doubles;
  std::vector<LengthConstraint> lengths;
  std::vector<AngleConstraint> angles;
  std::vector<CurveConstraint> curves;
  EdgeData<bool> cut;             // #E: true where the smoothness energy is cut (features, curves)
  // Energy weights copied from Design::params (Sec. 3.3).
  double lambda_star = 0.95, omega_c = 0, w_s = 0.01, w_d = 0.01, w_c = 0.01;
  int symmetry = 4;
  LengthPenalty length_penalty = LengthPenalty::Log;
};

struct MetricConstraintsResult {
  Status status;
  MetricConstraints constraints;
};

MetricConstraintsResult buildMetricConstraints(const Mesh& mesh, const Geometry& geometry,
                                               const Design& design,
                                               const MetricConstraintOptions& options = {});

// Unfolded displacement from the centroid of face t to the centroid of its neighbour across edge e,
// in B̄_t coordinates (the pair flattened by the hinge map).
Vec2 unfoldedCentroidOffset(const Mesh& mesh, const Geometry& geometry, int t, int e);

}  // namespace mf
