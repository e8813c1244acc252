// optimizeMetric: the metric customization of paper Sec. 3.2–3.3, minimized in log space 𝔤 = ln g
// by a damped inexact Newton method (Gauss–Newton plus second-order terms, Levenberg–Marquardt damping) and a monotone backtracking line search.
//
// Energy (DESIGN.md "Reading of the paper"; |X| is the total area of the faces in X, ‖·‖ the
// Frobenius norm, R̄ the hinge rotation taking B̄_t coordinates to those of the neighbour):
//   E = 1/|M| [ λ Σ_{(i,j)∈N} (|t_i|+|t_j|)/2 ‖𝔤_i − R̄ᵀ𝔤_j R̄‖²
//             + (1−λ) Σ_t |t| ‖Σ_{t_i∈N_t} (𝔤_t − R̄ᵀ𝔤_{t_i} R̄)‖² ]                  (E_s)
//     + w_s/|S_s| Σ_{(t,s)∈S_s} |t| ‖𝔤_t − ln(I/s²)‖²                                   (E_Ss)
//     + w_d/|D| [ Σ_doubles |t| ‖𝔤_t − ln(F⁻ᵀ C F⁻¹)‖² + Σ_lengths |t| r_l(𝔤_t)²
//               + Σ_angles |t| P_γ(d1, d2, 𝔤_t)² ]                                      (E_Sd∪Ad)
//     + w_c/|A_c| Σ_{A_c} ( |t| [ (ln|d|²_{t_n} − ln|d|²_t)/h_n − 2r ]²
//                           + (|t|+|t_x|)/2 [ ln|d|²_t − ln|d|²_{t_x} ]² )               (E_Ac)
//     + w_k/|K| Σ_K |t| P_0(d1, d2, 𝔤_t)²                 (E_K: corner sectors, metric_constraints.h)
//     + w_⟂/|A_c| Σ_{A_c} |t| P_0(d, n, 𝔤_t)²                        (curve orthogonality, w_perp)
//     + τ/|M| Σ_t |t| ‖𝔤_t‖²                                                           (gauge)
// with λ = (1 − ω_c/100) λ*, N / N_t the adjacencies not across cut edges, D the faces carrying
// doubles, lengths or angles other than the corner sectors K (double constraints are in the w_d
// group: they are the paper's S_d pairs in linear form), |d|²_{t_n} = dᵀ R̄ᵀ exp(𝔤_{t_n}) R̄ d (d
// transported to the neighbour), t_x the face across the curve. r_l = P(d, d, 1/l², 𝔤_t) (LengthPenalty::CosineLaw, the default), or
// ½ (ln dᵀe^𝔤d − ln(1/l²)) (Log), or the two joined at their zero (Hybrid; metric_constraints.h).
// P is Eq. 7's cosine-law penalty
//   P(d1, d2, c) = ln|d1+d2|²_g − ln(|d1|²_g + |d2|²_g + 2c);
// for an angle with target cosine γ (γ = 0 for N = 4) c = γ |d1|_g |d2|_g.
// The curve orthogonality term (MetricConstraints::w_perp, off by default; not in the paper's E_Ac)
// keeps the curve's tangent d and its normal n g-orthogonal, which App. B's proof assumes (a frame of
// g along the curve): without it the rate term can be met by turning an anisotropy against d instead
// of by sizing, and on flat domains whose only constraints are boundary curves (parallel anisotropy
// costs no smoothness there) the optimum is such a global anisotropy: flat_plate_holes, --auto
// boundary, converged (90 iterations) has 196 field singularities against 16 at the start;
// hele_shaw's |z| grows 0.15 → 2.6 on every face over 180 iterations. With w_perp = w_c both converge
// in 4–8 iterations with 14 / 205 singularities (test CurveOrthogonalityKeepsAFlatBoundaryDesignFrom…).
// The default stays the paper's energy: with w_perp = w_c on every shared mesh (CLI, curvature +
// features + boundary) fandisk converged in 6 iterations instead of 16 and its quads' min scaled
// Jacobian rose 0.029 → 0.40 (bunny 0.018 → 0.093), but hele_shaw's quads kept two holes open and
// plate_holes repaired 559 quads instead of 104.
// τ = kGaugeWeight = 1e-12: without constraints the covariant smoothness has a null space (the
// conformal factor, and parallel anisotropy on flat parts); this keeps the normal equations SPD
// while moving a constrained optimum by a relative ≤ τ / w (1e-10 for the default weights 0.01).
//
// Unknowns: (m, p, q) per face (𝔤 = m I + [[p, q], [q, −p]]); transport leaves m alone and is a
// phase on z = p + iq, so the linear terms (smoothness, scales, doubles, gauge) split exactly into a
// real #F least-squares problem in m and a complex one in z (trace and anisotropy decouple).
// Solvers:
//  - linear designs: the two split normal equations, by supernodal Cholesky (core/linalg) up to
//    kDirectMaxFaces faces, above that (when scales/doubles cover ≥ half the area, so the system is well
//    conditioned) by Jacobi-preconditioned CG (natively its products on two threads, the same iterates
//    as Eigen's ConjugateGradient; jacobiCg in optimize_metric.cpp) started from the data targets (stopping at
//    ‖∇E‖ ≤ cg_tolerance ‖∇E(start)‖; a direct solve if CG reaches its cap). One "iteration".
//  - otherwise a damped inexact Newton method with a monotone backtracking line search on the
//    interleaved 3#F system (pattern analyzed once). Newton's matrix is JᵀJ plus the nonlinear
//    residuals' Σ r ∇²r (central differences of their analytic gradients): Gauss–Newton alone
//    converges only linearly here, because the residuals stay large at the optimum (single lengths
//    that the smoothness keeps from being met). Each term's block of ½∇²r² is also projected onto
//    the positive semidefinite cone; that projected matrix (always positive definite) is factorized
//    by SupernodalCholesky and preconditions truncated CG (Steihaug) on Newton's own, possibly
//    indefinite, matrix; the factorization is reused while CG converges within a few iterations
//    (one that failed so at two consecutive iterations is then probed only every few iterations).
//    H and Hproj are assembled on a pattern fixed in advance (values copied and added in place).
//    Where CG meets negative curvature the step is the projected Newton step instead (same
//    preconditioned CG on the projected matrix, which converges): a truncated Newton–CG iterate
//    there made curvature + features designs creep for 50 iterations. Levenberg–Marquardt damping μ
//    (gain-ratio update, against the model the step came from) on top. An accepted full projected
//    step is also tried at 2, 4, 8 times its length while E keeps falling (extrapolate_projected, designs with single lengths;
//    the projected model is stiffer than E where terms had negative curvature clipped).
//    Newton's system is solved in one of two ways (MetricNewtonSolver):
//     - Full: the above on the whole 3#F matrix, a sparse factorization whenever a fresh one is needed.
//     - Strip: the nonlinear terms (and the damping) touch only the strip S, the faces of the curve,
//       length and angle terms; the rest R enters only the constant linear part L. L_RR (split into its
//       real m and complex z systems) is factorized once, the Schur complement Σ₀ = L_SS − L_SR L_RR⁻¹ L_RS
//       formed once (SupernodalCholesky::solveMany), and a "fresh factorization" is only the dense
//       Cholesky of Σ₀ + N_S + μ (3|S| unknowns). Solves are exact, so the steps are the Full ones
//       (with the shift on S only) at O(#F) per iteration. Its block-Jacobi variant (StripJacobi: the
//       strip block exact, R by L's diagonal, no sparse factorization at all, the start's two solves by
//       the same preconditioned CG) is for large meshes whose linear part is well conditioned.
//  - start (no warm start): z = p + iq from the linear part alone, then m exactly given that z
//    (ln dᵀe^𝔤d = m + ln dᵀe^Z d, so the curve terms are linear in m there; single lengths linearized
//    at their zero): two split factorizations. Without it Newton has to carry the constraints' sizes
//    (ln dᵀgd ≈ 5..15) from g = I through the stiff curve terms; kept only when it lowers E.
#pragma once
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/metric/metric.h"
#include "core/metric/metric_constraints.h"

namespace mf {

constexpr double kGaugeWeight = 1e-12;
// Linear designs (MetricLinearSolver::Auto): up to this many faces the split normal equations are
// factorized (exact, and fast at this size); above it, when data terms (scales, doubles) cover at
// least kConjugateGradientMinDataArea of the area (so the system is well conditioned: its smallest
// eigenvalue is the data weight), Jacobi-preconditioned CG solves them.
constexpr int kDirectMaxFaces = 15000;
constexpr double kConjugateGradientMinDataArea = 0.5;
// Newton iterations: CG iterations allowed on an earlier iteration's factorization (as preconditioner)
// before a fresh one is made (the measurements are in optimize_metric.cpp).
constexpr int kFrozenCgIterations = 8;
// A factorization that failed to precondition (CG reached kFrozenCgIterations) at two consecutive
// iterations is skipped (the fresh one is made at once) and probed again only every this many
// iterations: on fandisk (features + sizing) and Fig. 8's design the previous iteration's
// factorization failed at almost every iteration, so each probe cost 8 wasted CG iterations (about half
// a factorization): CG 228 → 148 and 558 → 396 there, the same iterates. Where it usually works
// (camelhead, spot with curvature + features + boundary) nothing changes; on bunny and rockerarm it
// engages a few times: 2 more factorizations, fewer CG iterations, a slightly lower final energy.
constexpr int kFrozenProbeInterval = 4;

enum class MetricLinearSolver {
  Auto,               // see kDirectMaxFaces
  Direct,             // sparse LDLᵀ of the m and z = p + iq systems
  ConjugateGradient,  // Jacobi-preconditioned CG (falls back to Direct at cg_max_iterations)
};

// Newton iterations (designs with nonlinear terms): how Newton's system is solved.
enum class MetricNewtonSolver {
  Auto,   // Strip when the nonlinear terms touch few faces (kStripMaxUnknowns, kStripMinFaceRatio), else Full
  Full,   // the whole 3#F projected Newton matrix factorized (sparse) whenever a fresh factorization is needed
  Strip,  // the constant linear part off the strip factorized once, a dense Schur complement on the strip
  StripJacobi,  // the strip block dense and exact, the rest by the linear part's diagonal (CG, no sparse factorization)
};
// Auto picks Strip when 3|S| ≤ kStripMaxUnknowns (S: the faces nonlinear terms touch) and |S| ≤
// #F / kStripMinFaceRatio. The exact variant's setup solves L_RR for |S| right-hand sides, which on
// lilium (6.6k faces, |S| = 344, 9 iterations) already costs what Full's factorizations save (0.98 s
// both); below that it wins (bunny, |S| = 231: 3.0 → 1.4 s CPU; camelhead, |S| = 166: 4.0 → 2.4 s).
// The block-Jacobi variant has no such setup; its dense Cholesky of 3|S| ≤ 1800 costs ≤ 2 GFlop.
// Strip on request up to kStripMaxUnknownsForced (memory: 8·k² bytes per dense matrix).
constexpr int kStripMaxUnknowns = 1800;
constexpr int kStripExactMaxUnknowns = 900;
constexpr int kStripMinFaceRatio = 8;
constexpr int kStripMaxUnknownsForced = 12000;
// Strip systems on meshes above kDirectMaxFaces whose data terms cover ≥ kConjugateGradientMinDataArea
// of the area (well conditioned, as for the linear designs' CG) use the block-Jacobi variant: no
// sparse factorization (igea's split one costs 11 s CPU and the exact Schur complement 38 s), the
// strip block exact, the rest by its diagonal; CG gets this many iterations per Newton step.
constexpr int kStripJacobiCgIterations = 500;

struct MetricOptions {
  int max_iterations = 50;        // Gauss–Newton iterations (outer); 0: only evaluate the start
  double energy_tol = 1e-9;       // stop when the relative energy decrease of a step is below this ...
  double gradient_tol = 1e-6;     // ... and ‖∇E‖ ≤ gradient_tol · ‖∇E(start)‖ (or E ≤ 1e-28)
  double initial_damping = 1e-8;  // Levenberg–Marquardt μ, relative to the mean diagonal of the linear part
  int max_line_search = 12;       // halvings of the step before the damping is raised
  MetricLinearSolver linear_solver = MetricLinearSolver::Auto;  // how a linear design is solved
  double cg_tolerance = 1e-7;     // CG stops at ‖∇E‖ ≤ cg_tolerance · ‖∇E(start)‖ (10× below gradient_tol)
  int cg_max_iterations = 3000;   // per block; then the direct factorization is used
  MetricNewtonSolver newton_solver = MetricNewtonSolver::Auto;  // Newton's linear systems (nonlinear designs)
  bool extrapolate_projected = true;  // try accepted full projected steps doubled, designs with single lengths (optimize_metric.cpp)
};

struct MetricResult {
  Status status;                  // NotConverged still carries the best metric found
  Metric metric;                  // logG per face (B̄_t coordinates)
  int iterations = 0;
  bool converged = false;
  bool linear = false;            // only linear terms: one factorization
  double energy_initial = 0, energy_final = 0;
  std::vector<double> energy_history;  // energy after each iteration, [0] = initial
  double gradient_initial = 0, gradient_final = 0;  // ‖∇E‖ at the start and at the result
  // Energy parts at the final metric (same weights as E): smoothness, scale, direction, curve.
  double energy_smoothness = 0, energy_scale = 0, energy_direction = 0, energy_curve = 0;
  // Table 1's S_δ: mean over sizing constraints of |l_g − l| / l · 100 with l_g = 1/√(dᵀ g d); every
  // single length counts once, every double constraint twice (d1 with l1, d2 with l2), every uniform
  // scale twice (l_g along g's two eigenvectors, target s). NaN when there are none.
  double size_deviation_pct = 0;
  // Table 1's θ_δ: mean over angle and double constraints of |angle_g(d1, d2) − target| in degrees,
  // angle_g = acos(d1ᵀ g d2 / (|d1|_g |d2|_g)), target = acos(cosAngle). NaN when there are none.
  double angle_deviation_deg = 0;
  // The same deviations per face, for heatmaps: the largest over the constraints on the face; NaN on
  // faces without a sizing (resp. angle) constraint. Size #F each.
  std::vector<double> face_size_deviation_pct, face_angle_deviation_deg;
  // Fig. 6's alignment error over double-constrained faces, in our column convention for F:
  // ‖Fᵀ g F − C‖²_F (zero iff F is g-orthonormal with the wanted angle; the paper writes the same
  // condition as ‖F⁻ᵀ g⁻¹ F⁻¹ − I‖² with F's rows as frame vectors). Median and 90th percentile; NaN
  // without double constraints.
  double alignment_error_p50 = 0, alignment_error_p90 = 0;
  double alignment_error_initial_p50 = 0, alignment_error_initial_p90 = 0;  // same for g = ḡ = I
  double time_s = 0;
  // Where the time went (profiling; process CPU seconds): building the problem, assembling the Gauss–Newton
  // systems, factorizations (symbolic + numeric), linear solves, energy evaluations (line search and
  // diagnostics), and how many factorizations / CG iterations were done.
  double time_build_s = 0, time_assembly_s = 0, time_factor_s = 0, time_solve_s = 0, time_energy_s = 0;
  int factorizations = 0, cg_iterations = 0;
  // CG iterations preconditioned by an earlier iteration's factorization that reached the cap and were
  // thrown away for a fresh factorization (included in cg_iterations).
  int cg_iterations_discarded = 0;
  // Strip Newton system (MetricNewtonSolver): used, its faces, and its dense factorizations (not in
  // `factorizations`, which counts the sparse ones).
  bool strip = false, strip_jacobi = false;
  int strip_faces = 0, strip_factorizations = 0;
  bool start_from_linearized = false;  // Newton started from the split linear start (see the header)
  bool cg_fallback = false;       // CG reached cg_max_iterations and the direct solve was used
};

MetricResult optimizeMetric(const Mesh& mesh, const Geometry& geometry, const MetricConstraints& constraints,
                            const MetricOptions& options = {}, const ProgressCallback& progress = {},
                            const Metric* warmStart = nullptr);

// The report's "metric" object (DESIGN.md keys iterations, converged, energy_initial, energy_final,
// size_deviation_pct, angle_deviation_deg, alignment_error_p50, alignment_error_p90, plus
// energy_history and time_s). Undefined measures (NaN) are written as null.
nlohmann::json metricReportToJson(const MetricResult& result);

}  // namespace mf
