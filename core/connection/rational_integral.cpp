// Closed-form ∫₀¹ (m s + n)/(a s² + b s + c) ds; the case analysis is in rational_integral.h.
#include "core/connection/rational_integral.h"

#include <cmath>
#include <limits>

#include "core/common/types.h"

namespace mf {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Roots closer than this (D' = b² − 4ac below kLogSeparation · b²) leave the partial fractions
// (which divide by √D') for the atanh/atan form, which is continuous through the double root.
constexpr double kLogSeparation = 0.01;
// Below this |w| = |Δ|/(2c+b)², S(w) uses its series; truncation error < |w|⁶/13 ≈ 8e-20.
constexpr double kDoubleRootW = 1e-3;

// ln(1 − x)/x, −1 at x = 0 (series below 1e-3: error < x⁵/6 ≈ 2e-16 relative).
double log1mOverX(double x) {
  if (std::abs(x) < 1e-3) return -(1 + x * (0.5 + x * (1.0 / 3 + x * 0.25)));
  return std::log1p(-x) / x;
}

}  // namespace

RationalIntegral integrateRational(double m, double n, double a, double b, double c) {
  RationalIntegral r;
  if (!std::isfinite(m) || !std::isfinite(n) || !std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c) ||
      !(c > 0) || !(a + b + c > 0)) {
    r.value = kNaN;
    return r;
  }
  if (m == 0 && n == 0) return r;  // exactly 0 in every case (keeps g ≡ const exact)

  // ---- Series: 1/Q = (1/c) Σ r_k s^k, r₀ = 1, r₁ = −β, r_k = −β r_{k−1} − α r_{k−2}.
  if (std::abs(a) + std::abs(b) <= kSeriesSigma * c) {
    r.kind = RationalCase::Series;
    const double alpha = a / c, beta = b / c;
    double rPrev = 0, rk = 1, sum = 0;
    for (int k = 0; k < 200; ++k) {
      sum += rk * (n / (k + 1) + m / (k + 2));
      const double rNext = -beta * rk - alpha * rPrev;
      rPrev = rk;
      rk = rNext;
      // |r_k| ≤ σ^{k/2} (σ = |α| + |β| ≤ 0.1), so two consecutive small terms end it.
      if (std::abs(rk) + std::abs(rPrev) < 1e-18) break;
    }
    r.value = sum / c;
    return r;
  }

  const double Dp = b * b - 4 * a * c;  // −Δ
  // ---- Log: two well separated real roots r₁ = q/a (possibly ∞), r₂ = c/q, both outside [0, 1].
  if (Dp > kLogSeparation * b * b) {
    r.kind = RationalCase::Log;
    const double sb = b >= 0 ? 1.0 : -1.0;
    const double sq = std::sqrt(Dp);
    const double q = -0.5 * (b + sb * sq);
    const double x1 = a / q, x2 = q / c;  // 1/r₁, 1/r₂, both < 1
    if (!(x1 < 1) || !(x2 < 1)) {
      r.value = kNaN;  // a root in [0, 1]: Q changes sign
      return r;
    }
    // T(r) = (m r + n) ln(1 − 1/r) = m ln(1 − x)/x + n ln(1 − x), x = 1/r.
    const double T1 = m * log1mOverX(x1) + n * std::log1p(-x1);
    const double T2 = m * log1mOverX(x2) + n * std::log1p(-x2);
    r.value = (T1 - T2) / (-sb * sq);  // a (r₁ − r₂) = −sign(b) √D'
    return r;
  }

  // ---- Atan / Atanh / DoubleRoot (here a > 0: 4ac ≥ (1 − kLogSeparation) b² and not Series).
  if (!(a > 0)) {
    r.value = kNaN;
    return r;
  }
  const double Delta = -Dp;
  const double p = 2 * c + b;
  double J;
  if (p > 0) {
    const double w = Delta / (p * p);
    double S;
    if (std::abs(w) < kDoubleRootW) {
      r.kind = RationalCase::DoubleRoot;
      S = 1 - w * (1.0 / 3 - w * (1.0 / 5 - w * (1.0 / 7 - w * (1.0 / 9 - w / 11))));
    } else if (w > 0) {
      r.kind = RationalCase::Atan;
      const double z = std::sqrt(w);
      S = std::atan(z) / z;
    } else {
      r.kind = RationalCase::Atanh;
      const double z = std::sqrt(-w);
      if (!(z < 1)) {
        r.value = kNaN;
        return r;
      }
      S = std::atanh(z) / z;
    }
    J = 2 * S / p;
  } else {
    // 2c + b ≤ 0 is only possible with complex roots (Δ > 0).
    if (!(Delta > 0)) {
      r.value = kNaN;
      return r;
    }
    r.kind = RationalCase::Atan;
    const double sd = std::sqrt(Delta);
    J = 2 / sd * std::atan2(sd, p);
  }
  const double L = std::log1p((a + b) / c);  // ln(Q(1)/Q(0))
  const double K = (L - b * J) / (2 * a);    // ∫ s/Q, from (2as + b)/Q = Q'/Q
  r.value = n * J + m * K;
  return r;
}

GaussLegendreRule gaussLegendre01(int n) {
  GaussLegendreRule rule;
  if (n <= 0) return rule;
  rule.nodes.resize(n);
  rule.weights.resize(n);
  // P_n'(x) by the three-term recurrence and P_n' = n (x P_n − P_{n−1}) / (x² − 1); P_n(x) through pn.
  auto derivative = [n](double x, double& pn) {
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    pn = n == 1 ? x : p1;
    const double pnm1 = n == 1 ? 1 : p0;
    return n * (x * pn - pnm1) / (x * x - 1);
  };
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    for (int it = 0; it < 100; ++it) {  // Newton on P_n
      double pn;
      const double dp = derivative(x, pn);
      const double dx = pn / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    double pn;
    const double dp = derivative(x, pn);  // at the converged node, for the weight
    const double w = 2 / ((1 - x * x) * dp * dp);
    // Map [−1, 1] → [0, 1]: s = (1 ∓ x)/2, weight w/2.
    rule.nodes[i] = 0.5 * (1 - x);
    rule.nodes[n - 1 - i] = 0.5 * (1 + x);
    rule.weights[i] = rule.weights[n - 1 - i] = 0.5 * w;
  }
  return rule;
}

}  // namespace mf
