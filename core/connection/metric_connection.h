// metricConnection: the Levi-Civita connection of a customized metric g (paper Sec. 4.1, 4.2 and
// App. A, Eqs. 8, 11, 12), as the Connection the field stage reads (core/field/connection.h).
//
// Basis (Sec. 4.1): toBasis[t] = G_t = √g_t (principal root), B_t = B̄_t G_t⁻¹, which is g_t-orthonormal.
//
// Transport across an interior edge e, f0 = face(halfedge(e,0)) → f1 = face(halfedge(e,1)):
//  1. Edge-midpoint metric (Sec. 4.2), in B̄_f0 coordinates: g_e = ½ (g_f0 + R̄ᵀ g_f1 R̄), R̄ = Rot(θ̄_e)
//     (θ̄_e maps B̄_f0 angles to B̄_f1 angles, so coordinates map x₁ = R̄ x₀ and a tensor of f1 reads
//     R̄ᵀ g R̄ in f0). G_e = √g_e; in B̄_f1 coordinates it is R̄ G_e R̄ᵀ. Boundary edges use the face's own G_t.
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
// Accuracy (tests/core/connection, pulled-back metrics on refined grids): per-edge transport error
// O(h³) away from the boundary (the correction itself is O(h)); O(h) on faces touching a boundary,
// which use their own G_t at the boundary-edge midpoint. Vertex holonomy of a flat g → 0 (O(h⁴) inside);
// for a curved g the holonomy summed over a region converges to ∫K dA_g at O(h²), while the single-
// vertex value carries an O(1)-relative error (the CR interpolant's gradient jumps inside a dual cell).
// The CR gradient divides by the triangle's height, so sliver triangles amplify midpoint-value noise
// into large corrections (skull.obj, min angle 0.1°: up to ~20 rad on a few edges).
#pragma once
#include <array>

#include "core/common/status.h"
#include "core/connection/rational_integral.h"
#include "core/field/connection.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/metric/metric.h"

namespace mf {

struct ConnectionOptions {
  int quadrature_points = 0;  // 0: closed form (App. A); n in [1, 200]: n-point Gauss–Legendre per half dual edge
};

struct ConnectionResult {
  Status status;
  Connection connection;
  double seconds = 0;
  // Diagnostics: how many half dual edges each closed-form case evaluated (index = RationalCase;
  // all zero with quadrature), and the largest |angle − thetaBar| (rad).
  std::array<long, kRationalCaseCount> segmentCases{};
  double maxCorrection = 0;
};

ConnectionResult metricConnection(const Mesh& mesh, const Geometry& geometry, const Metric& metric,
                                  const ConnectionOptions& options = {});

}  // namespace mf
