// integrateRational: ∫₀¹ (m s + n) / (a s² + b s + c) ds in closed form (paper App. A, "Discrete
// evaluation": the rotation 1-form of Eq. 11 along a straight segment with a linear G is of this
// form). Also the Gauss–Legendre rule the quadrature variant of the connection uses.
//
// Precondition: Q(s) = a s² + b s + c > 0 on [0, 1] (it is det G(s) of an SPD-valued segment), so
// c = Q(0) > 0 and Q(1) = a + b + c > 0. The cases, by the discriminant Δ = 4ac − b²:
//   Series     (|a| + |b|) ≤ kSeriesSigma · c: 1/Q = (1/c) Σ r_k s^k with r_k = −β r_{k−1} − α r_{k−2}
//              (β = b/c, α = a/c); converges like (kSeriesSigma)^{k/2}. The typical case on a fine mesh.
//   Log        Δ < 0 with well separated real roots r₁, r₂ (outside [0, 1]): partial fractions,
//              ∫ = [T(r₁) − T(r₂)] / (a (r₁ − r₂)), T(r) = (m r + n) ln(1 − 1/r), evaluated through
//              x = 1/r with log1p so that a → 0 (one root → ∞, the linear case) is continuous.
//   Atanh      Δ < 0 near a double root: J = ∫ 1/Q = 2/(2c+b) · atanh(z)/z, z = √(−Δ)/(2c+b) (|z| < 1).
//   Atan       Δ > 0: J = (2/√Δ) atan2(√Δ, 2c + b).
//   DoubleRoot |Δ| ≪ (2c+b)²: J = 2/(2c+b) · S(w), S(w) = Σ (−w)^k/(2k+1), w = Δ/(2c+b)² — the common
//              limit of Atan and Atanh (S(0) = 1 is the exact double-root value 2/(2c+b)).
//   In the last three, a > 0 and ∫ = n J + m K with K = ∫ s/Q = (ln(Q(1)/Q(0)) − b J) / (2a).
// For the connection, Q(s) = det(A + s D) with A SPD and D symmetric, so Q(s) = det A · Π(1 + s μ_i),
// μ_i the (real) eigenvalues of A^{-1/2} D A^{-1/2}: Δ = −(det A)² (μ₁ − μ₂)² ≤ 0. Only Series, Log,
// Atanh and DoubleRoot (Δ = 0: μ₁ = μ₂, e.g. a conformal change of G) occur there; Atan serves
// general inputs and is tested on its own.
#pragma once
#include <vector>

namespace mf {

enum class RationalCase { Series = 0, Log = 1, Atanh = 2, Atan = 3, DoubleRoot = 4 };
constexpr int kRationalCaseCount = 5;

// Above this (|a| + |b|)/c the closed forms replace the series (see the header comment).
constexpr double kSeriesSigma = 0.1;

struct RationalIntegral {
  double value = 0;
  RationalCase kind = RationalCase::Series;
};

// NaN when the precondition visibly fails (c <= 0, Q(1) <= 0 or a non-finite coefficient).
RationalIntegral integrateRational(double m, double n, double a, double b, double c);

// n-point Gauss–Legendre rule on [0, 1] (nodes by Newton on P_n, converged to rounding).
struct GaussLegendreRule {
  std::vector<double> nodes, weights;
};
GaussLegendreRule gaussLegendre01(int n);

}  // namespace mf
