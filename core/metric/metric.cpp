// Closed-form exp / log / sqrt of symmetric 2x2 matrices (paper Sec. 3.2) and their derivatives.
// See sym2.h for the m / p / q / ρ split.
#include "core/metric/metric.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/metric/sym2.h"

namespace mf {
namespace sym2 {

double sinhc(double rho) {
  if (std::abs(rho) < kSeriesRho) {
    const double r2 = rho * rho;
    // 1 + ρ²/3! + ρ⁴/5! + ρ⁶/7!
    return 1 + r2 / 6 * (1 + r2 / 20 * (1 + r2 / 42));
  }
  return std::sinh(rho) / rho;
}

double sinhcPrimeOverRho(double rho) {
  if (std::abs(rho) < kSeriesRho) {
    const double r2 = rho * rho;
    // Σ_{k≥1} 2k ρ^{2k-2} / (2k+1)!  = 1/3 + ρ²/30 + ρ⁴/840 + ...
    return 1.0 / 3 + r2 / 30 + r2 * r2 / 840;
  }
  return (rho * std::cosh(rho) - std::sinh(rho)) / (rho * rho * rho);
}

ExpGrad expSymGrad(const Mat2& logG) {
  const double a = logG(0, 0), b = 0.5 * (logG(0, 1) + logG(1, 0)), c = logG(1, 1);
  const double m = 0.5 * (a + c), p = 0.5 * (a - c), q = b;
  const double rho = std::hypot(p, q);
  const double em = std::exp(m);
  const double ch = std::cosh(rho), sc = sinhc(rho), sp = sinhcPrimeOverRho(rho);
  Mat2 P;
  P << p, q, q, -p;
  ExpGrad r;
  r.value = em * (ch * Mat2::Identity() + sc * P);
  // exp(𝔤) = e^m (cosh ρ I + sinhc(ρ) P). With dρ/dp = p/ρ, d cosh ρ/dp = sinh ρ · p/ρ = sc · p,
  // d sinhc/dp = sinhc'(ρ) p/ρ = sp · p. So
  //   ∂/∂p = e^m (sc p I + sp p P + sc [[1,0],[0,−1]]),  ∂/∂q = e^m (sc q I + sp q P + sc [[0,1],[1,0]]),
  //   ∂/∂m = exp(𝔤).  Chain: a → (m, p) = (½, ½), c → (½, −½), b → q.
  Mat2 Jp, Jq;
  Jp << 1, 0, 0, -1;
  Jq << 0, 1, 1, 0;
  const Mat2 dp = em * (sc * p * Mat2::Identity() + sp * p * P + sc * Jp);
  const Mat2 dq = em * (sc * q * Mat2::Identity() + sp * q * P + sc * Jq);
  const Mat2 dm = r.value;
  r.d[0] = 0.5 * (dm + dp);
  r.d[1] = dq;
  r.d[2] = 0.5 * (dm - dp);
  return r;
}

QuadFormGrad quadFormExp(const Mat2& logG, const Vec2& u, const Vec2& v) {
  const ExpGrad e = expSymGrad(logG);
  QuadFormGrad r;
  r.value = u.dot(e.value * v);
  for (int k = 0; k < 3; ++k) r.grad[k] = u.dot(e.d[k] * v);
  return r;
}

}  // namespace sym2

Mat2 expSym(const Mat2& logG) {
  const double a = logG(0, 0), b = 0.5 * (logG(0, 1) + logG(1, 0)), c = logG(1, 1);
  const double m = 0.5 * (a + c), p = 0.5 * (a - c), q = b;
  const double rho = std::hypot(p, q);
  const double em = std::exp(m), ch = std::cosh(rho), sc = sym2::sinhc(rho);
  Mat2 r;
  r << em * (ch + sc * p), em * sc * q, em * sc * q, em * (ch - sc * p);
  return r;
}

// log of an SPD matrix g = m' I + [[p', q'], [q', −p']] with eigenvalues λ± = m' ± ρ'.
// log g = ½ ln(λ+ λ−) I + artanh(ρ'/m') / ρ' · [[p', q'], [q', −p']]  (artanh(x)/x by series near 0).
// For a non-SPD input (λ− ≤ 0) the result is NaN; callers validate.
Mat2 logSym(const Mat2& g) {
  const double a = g(0, 0), b = 0.5 * (g(0, 1) + g(1, 0)), c = g(1, 1);
  const double mp = 0.5 * (a + c), pp = 0.5 * (a - c), qp = b;
  const double rp = std::hypot(pp, qp);
  const double lp = mp + rp;
  // λ− from the determinant avoids the cancellation in m' − ρ' for strongly anisotropic g.
  const double lm = (a * c - b * b) / lp;
  if (!(lp > 0) || !(lm > 0)) return Mat2::Constant(std::numeric_limits<double>::quiet_NaN());
  const double m = 0.5 * (std::log(lp) + std::log(lm));
  // ρ = artanh(ρ'/m') = ½ ln(λ+/λ−); factor = ρ/ρ'.
  const double x = rp / mp;
  double factor;
  if (x < 1e-4) {
    // artanh(x)/x = 1 + x²/3 + x⁴/5 + ...; error < x⁶/7 ≈ 1.4e-25.
    const double x2 = x * x;
    factor = (1 + x2 / 3 + x2 * x2 / 5) / mp;
  } else {
    factor = 0.5 * (std::log(lp) - std::log(lm)) / rp;
  }
  Mat2 r;
  r << m + factor * pp, factor * qp, factor * qp, m - factor * pp;
  return r;
}

Mat2 sqrtSym(const Mat2& g) {
  // Principal sqrt of SPD 2x2: √g = (g + √det g · I) / √(tr g + 2√det g)  (Cayley–Hamilton).
  const Mat2 gs = 0.5 * (g + g.transpose());
  const double det = gs.determinant();
  if (!(det > 0) || !(gs.trace() > 0)) return Mat2::Constant(std::numeric_limits<double>::quiet_NaN());
  const double s = std::sqrt(det);
  const double t = std::sqrt(gs.trace() + 2 * s);
  return (gs + s * Mat2::Identity()) / t;
}

Mat2 sqrtExpSym(const Mat2& logG) { return expSym(0.5 * logG); }

}  // namespace mf
