// Closed-form functions of symmetric 2x2 matrices and their analytic derivatives (paper Sec. 3.2:
// the metric lives in log space, g = exp(𝔤)).
//
// Split 𝔤 = [[a, b], [b, c]] = m I + [[p, q], [q, −p]] with m = (a+c)/2, p = (a−c)/2, q = b,
// ρ = √(p² + q²). Then [[p, q], [q, −p]]² = ρ² I, so
//   exp(𝔤) = e^m (cosh ρ I + sinh ρ / ρ · [[p, q], [q, −p]])
// and every function below is closed form. sinh ρ / ρ and its derivatives use a Taylor series near
// ρ = 0 (below kSeriesRho) so nothing divides by a vanishing ρ.
#pragma once
#include "core/common/types.h"

namespace mf {
namespace sym2 {

// Below this ρ the functions of ρ use their Taylor series. At ρ = 1e-3 the series for
// sinh(ρ)/ρ truncated after ρ^8 has error < ρ^10/10! ≈ 3e-37, far below double precision, while the
// closed forms lose ~ε/ρ² ≈ 2e-10 relative accuracy in the derivative terms there.
constexpr double kSeriesRho = 1e-3;

// sinh(ρ)/ρ.
double sinhc(double rho);
// (d/dρ (sinh ρ/ρ)) / ρ = (ρ cosh ρ − sinh ρ)/ρ³ — smooth and even in ρ, 1/3 at 0.
double sinhcPrimeOverRho(double rho);

// The three components (a, b, c) of a symmetric matrix and back.
inline Eigen::Vector3d toAbc(const Mat2& S) { return {S(0, 0), 0.5 * (S(0, 1) + S(1, 0)), S(1, 1)}; }
inline Mat2 fromAbc(double a, double b, double c) { return (Mat2() << a, b, b, c).finished(); }
inline Mat2 fromAbc(const Eigen::Vector3d& x) { return fromAbc(x[0], x[1], x[2]); }

// u^T exp(𝔤) v and its gradient with respect to (a, b, c) of 𝔤 = [[a, b], [b, c]].
struct QuadFormGrad {
  double value = 0;
  Eigen::Vector3d grad = Eigen::Vector3d::Zero();  // ∂/∂a, ∂/∂b, ∂/∂c
};
QuadFormGrad quadFormExp(const Mat2& logG, const Vec2& u, const Vec2& v);

// exp(𝔤) and its three partial derivatives ∂exp(𝔤)/∂a, ∂/∂b, ∂/∂c (each a symmetric 2x2 matrix).
struct ExpGrad {
  Mat2 value;
  Mat2 d[3];
};
ExpGrad expSymGrad(const Mat2& logG);

}  // namespace sym2
}  // namespace mf
