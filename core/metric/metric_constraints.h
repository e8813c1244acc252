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
//   corner sectors of those curves, with    → angle constraints (Eq. 1) on every face of a sector of
//   autos.curvature                           10°–45° between two curve edges, at a vertex where three
//                                             or more meet: the two edge directions g-orthogonal, in
//                                             their own group E_K (w_k); the curvature frame yields
//                                             there (the .cpp's kCornerSectorMaxDeg: why, measured)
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
  bool corner = false;  // an automatic corner sector's: in E_K (weight w_k over the corner faces), not in |D|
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

// How a single length dᵀ g d = 1/l² (Eq. 3) is penalized (optimize_metric.h's E_Sd term), with
// Q = dᵀe^𝔤d, c = 1/l², u = ln(Q/c):
//  - CosineLaw (default): Eq. 7's P(d, d, c) = ln(2Q/(Q + c)) = u/2 − u²/8 + …, as the paper writes
//    it (DESIGN.md). It is bounded by ln 2 where the metric is too short along d (Q > c): a length
//    the surroundings pull 3.7× below its target (Q/c = 14, fandisk's straight feature edges next
//    to curved ones) is pulled back by dP/du = c/(Q + c) = 0.07 instead of ½, and P is concave
//    there, so Newton's matrix is indefinite and the projected steps converged linearly (before
//    optimize_metric.cpp's kProjectedExtrapolations). Too long
//    (Q < c, the side where Eq. 4's ε bound is violated) it is steeper than the log (slope → 1).
//  - Log: r = ½ u, P's tangent at its zero, symmetric in log scale, no saturation.
//  - Hybrid: P where Q ≤ c, ½ u where Q > c (r, r' continuous at u = 0).
// Measured S_δ (%) / iterations, Eq. 4 sizing with SizingCurvature::Chord (bench_metric --auto …,sizing):
//                      CosineLaw        Log            Hybrid
//   fandisk (f)        25.5 / 50 (nc)   25.9 / 18      22.9 / 20   (CosineLaw, extrapolated: 25.45 / 16)
//   camelhead (b)      15.0 / 32        14.9 / 33      14.0 / 34
//   spot (f, b)        9.26 / 5         8.71 / 5       8.55 / 5
//   lilium (b)         26.5 / 10        27.6 / 7       24.4 / 7
//   flat_plate_holes   38.5 / 7         67.4 / 6       48.5 / 6
//   hele_shaw (b)      41.1 / 33        66.6 / 23      51.2 / 19
//   cat_head (b)       15.4 / 4         21.3 / 4       19.5 / 4
// (without MetricOptions::extrapolate_projected; nc: not converged at 50, energy still falling by
// ~1e-6 per step; fandisk CPU 8.0 / 4.2 / 4.3 s, extrapolated CosineLaw 3.7 s.)
// The flat domains' lengths are overshot (l_g > l around their holes) once the too-short side pulls
// harder, so CosineLaw stays the default: it is never worse than the per-side geodesic sizing was.
enum class LengthPenalty { Log, CosineLaw, Hybrid };

struct MetricConstraints {
  std::vector<ScaleTarget> scales;
  std::vector<LogTarget> doubles;
  std::vector<LengthConstraint> lengths;
  std::vector<AngleConstraint> angles;
  std::vector<CurveConstraint> curves;
  EdgeData<bool> cut;             // #E: true where the smoothness energy is cut (features, curves)
  // Energy weights copied from Design::params (Sec. 3.3).
  double lambda_star = 0.95, omega_c = 0, w_s = 0.01, w_d = 0.01, w_c = 0.01;
  // E_K's weight (corner sectors, over their own area |K|; not a paper term): 30 w_d. At w_d the
  // sector stays near where the curvature frames and the smoothness around hold it (bob_small's tail
  // tip: 36° → 43° and 42° → 48° in g, one still below 45°); 10, 30 and 100 w_d gave the same quads
  // on bob_small and cat_head, 30 w_d sectors of 88–89°.
  double w_k = 0.3;
  // Weight of the curve faces' orthogonality term P(d, n, 0)² (optimize_metric.h): the metric keeps the
  // curve's tangent d and normal n g-orthogonal, the premise of App. B (r = κ makes the curve a
  // g-geodesic only in a frame where dᵀgn = 0). 0 (the default) leaves it out, as the paper's E_Ac.
  double w_perp = 0;
  int symmetry = 4;
  LengthPenalty length_penalty = LengthPenalty::CosineLaw;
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
