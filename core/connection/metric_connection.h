// metricConnection: the Levi-Civita connection of a customized metric g (paper Sec. 4.1, 4.2 and
// App. A, Eqs. 8, 11, 12), as the Connection the field stage reads (core/field/connection.h).
//
// Basis (Sec. 4.1): toBasis[t] = G_t = √g_t (principal root), B_t = B̄_t G_t⁻¹, which is g_t-orthonormal.
//
// Transport across an interior edge e, f0 = face(halfedge(e,0)) → f1 = face(halfedge(e,1)):
//  1. Edge-midpoint metric (Sec. 4.2), in B̄_f0 coordinates: g_e = ½ (g_f0 + R̄ᵀ g_f1 R̄), R̄ = Rot(θ̄_e)
//     (θ̄_e maps B̄_f0 angles to B̄_f1 angles, so coordinates map x₁ = R̄ x₀ and a tensor of f1 reads
//     R̄ᵀ g R̄ in f0). G_e = √g_e; in B̄_f1 coordinates it is R̄ G_e R̄ᵀ. Boundary edges: see below.
//  2. Inside each face, G(u, v) is the linear (Crouzeix–Raviart) interpolant of its three edge-midpoint
//     values, in the face's (u, v) = B̄_t coordinates; G(centroid) = their mean Ĝ_t.
//  3. Rotation 1-form (Eq. 11): det G · ω₁₂ = (G₁₁,v − G₂₁,u, G₁₂,v − G₂₂,u) G (du, dv)ᵀ. A vector
//     parallel-transported in the metric G(u,v)² keeps its g-length and its coordinates in the moving
//     g-orthonormal frame B̄ G⁻¹ turn counter-clockwise by ∫ω₁₂ (checked against the Christoffel-symbol
//     ODE in the tests). Along a straight segment p → p + d with G(s) = A + s D the integrand is
//     (m s + n)/(a s² + b s + c): n = w·(A d), m = w·(D d), a = det D, b = tr(adj(A) D), c = det A,
//     w the constant row vector above; integrateRational evaluates it in closed form.
//  4. Frame alignment at the centroid. The interpolated frame B̄_t Ĝ_t⁻¹ and the face basis
//     B_t = B̄_t G_t⁻¹ are orthonormal for two different metrics (Ĝ_t² ≠ g_t in general), so no
//     rotation maps one onto the other; coordinates map by M = Ĝ_t G_t⁻¹ (det M > 0). We use the rotation
//     of its polar decomposition M = Rot(α_t) P (P SPD): α_t = atan2(M₂₁ − M₁₂, M₁₁ + M₂₂). It is the
//     rotation closest to M (Frobenius), and the mean over all directions φ of the angle change
//     arg(M e^{iφ}) − φ, because the change caused by an SPD P is odd about each eigenvector of P.
//     α_t = 0 whenever Ĝ_t = G_t (e.g. g constant, or g ≡ I).
//  Per halfedge h of face t (edge e): H_h = α_t + ∫_{centroid → midpoint(e)} ω₁₂. Then
//     angle[e] = θ̄_e + H_{h0} − H_{h1}
//  (leave f0's basis for its interpolated frame, ride to the midpoint, cross by θ̄ — the two midpoint
//  frames B̄_f0 G_e⁻¹ and B̄_f1 (R̄ G_e R̄ᵀ)⁻¹ differ exactly by R̄ — ride to f1's centroid, which is
//  −∫ of the segment centroid → midpoint in f1, and align with B_f1, which is −α_f1).
//  For g ≡ I every G is exactly I (tensor transport acts on the deviatoric part only, so isotropic
//  tensors are transported exactly), so angle == thetaBar bit for bit. The result is not wrapped;
//  the correction H_{h0} − H_{h1} cancels between an edge's two endpoints, so Σ_v curvature = 2πχ.
//
// Boundary edges (Sec. 4.2 gives no average there). A face with one boundary edge b extrapolates
// G_b = 3 G_t − G_a − G_c (a, c its interior edges), so that the CR interpolant's centroid value is
// the face's own G_t; this is exact for a linear G and O(h²) for a smooth one (if it is further
// than ½ from G_t relative to G_t — a rough metric, where it could be nearly singular — G_b = G_t). A face with two or three boundary edges uses G_t at them (O(h) error, corners only).
// ConnectionOptions::boundary_extrapolation = false gives G_t everywhere (boundary holonomy O(h)).
//
// Accuracy (tests/core/connection, pulled-back metrics on refined grids): per-edge transport error
// O(h³) away from the boundary (the correction itself is O(h)); O(h²) holonomy at boundary-adjacent
// vertices, O(h) transport error only on faces with two boundary edges. Vertex holonomy of a flat g
// → 0 (O(h⁴) inside); a field given one direction of a parallel frame reproduces it to O(h²)
// (inverse-design test). For a curved g the holonomy summed over a region converges to ∫K dA_g at
// O(h²), while the single-vertex value carries an O(1)-relative error (the CR interpolant's gradient
// jumps inside a dual cell).
//
// Slivers. The CR gradient divides by the triangle's heights (∇λ_i = rot90(edge_i)/2A), so a sliver
// amplifies the O(h|∇G|) disagreement of its midpoint values (averages with neighbours whose
// centroids are far from the sliver's) into a gradient O(|∇G| H / h_min): on skull.obj (min angle
// 0.1°) a curvature metric gave corrections up to 19.6 rad on a few edges, each a ± curvature dipole
// at its two endpoints that the field turns into singularity pairs. Guard (max_gradient_ratio = κ),
// per face, against what the neighbours' values support:
//  * ∇_LS, the least-squares gradient of G from the neighbours' G (transported into B̄_t) at their
//    centroids (offsets along the dual paths). If ‖∇_CR‖ > κ ‖∇_LS‖ the midpoint values become the
//    linear field Ĝ + ∇_LS·(m_k − c) (shrunk towards Ĝ until SPD).
//  * Q_t = max over the interior edges of ‖G_nbr − G_t‖_F / (dual path length), the largest
//    difference quotient. For a linear G, ‖∇G‖ ≤ √2 Q_t on an equilateral triangle (the three dual
//    directions are 60° apart: max_k ‖∇G·u_k‖² ≥ ½ ‖∇G‖²); a gradient still above κ Q_t has its
//    deviations G_k − Ĝ scaled to κ Q_t (convex, so still SPD).
// κ = 4 leaves a factor ~2.8 for distorted but sound triangles. Ĝ and α_t are unchanged, and the
// guard acts on the per-halfedge H only, so Gauss–Bonnet and the g ≡ I and constant-g cases stay
// exact (∇G = 0 there), and on well-shaped meshes with a smooth g it never triggers (tested), so
// the accuracy above is unchanged.
#pragma once
#include <array>

#include "core/common/status.h"
#include "core/connection/rational_integral.h"
#include "core/field/connection.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/metric/metric.h"

namespace mf {

// κ of the sliver guard: a CR gradient of G more than κ times the neighbours' difference quotient is noise.
constexpr double kDefaultMaxGradientRatio = 4;

struct ConnectionOptions {
  int quadrature_points = 0;  // 0: closed form (App. A); n in [1, 200]: n-point Gauss–Legendre per half dual edge
  double max_gradient_ratio = kDefaultMaxGradientRatio;  // κ of the sliver guard (see "Slivers"); 0 disables it
  bool boundary_extrapolation = true;  // a face's one boundary-edge midpoint extrapolated (see "Boundary edges"); false: G_t
};

struct ConnectionResult {
  Status status;
  Connection connection;
  double seconds = 0;
  // Diagnostics: how many half dual edges each closed-form case evaluated (index = RationalCase;
  // all zero with quadrature), and the largest |angle − thetaBar| (rad).
  std::array<long, kRationalCaseCount> segmentCases{};
  double maxCorrection = 0;
  long guardedFaces = 0;  // faces whose CR gradient the sliver guard scaled down
};

ConnectionResult metricConnection(const Mesh& mesh, const Geometry& geometry, const Metric& metric,
                                  const ConnectionOptions& options = {});

}  // namespace mf
