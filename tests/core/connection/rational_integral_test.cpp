// integrateRational against high-order composite Gauss–Legendre in each closed-form case, and the
// sign/formula of Eq. 11 against the parallel-transport ODE of the Levi-Civita connection.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/types.h"
#include "core/connection/rational_integral.h"
#include "core/metric/metric.h"

namespace {

using mf::Mat2;
using mf::Vec2;

// Composite Gauss–Legendre (64 panels × 20 points) of (m s + n)/Q(s). Q > 0 on [0, 1] is analytic in a
// neighbourhood whose size is at least the root distance, so each panel's error is far below 1e-16
// relative whenever the roots are farther than ~1e-2 from [0, 1] (all cases generated here).
double reference(double m, double n, double a, double b, double c) {
  static const mf::GaussLegendreRule rule = mf::gaussLegendre01(20);
  const int panels = 64;
  double sum = 0;
  for (int p = 0; p < panels; ++p)
    for (std::size_t j = 0; j < rule.nodes.size(); ++j) {
      const double s = (p + rule.nodes[j]) / panels;
      sum += rule.weights[j] / panels * (m * s + n) / ((a * s + b) * s + c);
    }
  return sum;
}

// Smallest value of Q on [0, 1], to keep generated cases valid (Q > 0) and away from a root.
double minQ(double a, double b, double c) {
  double q = std::min(c, a + b + c);
  if (a > 0) {
    const double s = -b / (2 * a);
    if (s > 0 && s < 1) q = std::min(q, (a * s + b) * s + c);
  }
  return q;
}

TEST(GaussLegendre, IntegratesPolynomialsUpToDegree2nMinus1Exactly) {
  for (int n : {1, 2, 5, 20, 64}) {
    const auto rule = mf::gaussLegendre01(n);
    ASSERT_EQ(rule.nodes.size(), static_cast<std::size_t>(n));
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double sum = 0;
      for (int j = 0; j < n; ++j) sum += rule.weights[j] * std::pow(rule.nodes[j], k);
      // The exact value 1/(k+1); rounding in n terms of size ≤ 1: a few n·ε.
      EXPECT_NEAR(sum, 1.0 / (k + 1), 50 * n * 1e-16) << "n=" << n << " k=" << k;
    }
  }
}

TEST(RationalIntegral, MatchesCompositeGaussInEveryCase) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  int hits[mf::kRationalCaseCount] = {};
  auto check = [&](double m, double n, double a, double b, double c, const char* what) {
    const auto r = mf::integrateRational(m, n, a, b, c);
    const double ref = reference(m, n, a, b, c);
    // Scale of the integrand: (|m| + |n|)/min Q. The closed forms lose at most ~2 digits (K's
    // cancellation is bounded by 4c/|b| ≤ 80 outside the series region, see rational_integral.cpp),
    // so 1e-12 of the scale is a safe bound.
    const double scale = (std::abs(m) + std::abs(n)) / minQ(a, b, c);
    EXPECT_NEAR(r.value, ref, 1e-12 * scale) << what << " m=" << m << " n=" << n << " a=" << a << " b=" << b
                                             << " c=" << c << " case=" << static_cast<int>(r.kind);
    ++hits[static_cast<int>(r.kind)];
    return r.kind;
  };
  // Exact special cases.
  EXPECT_EQ(check(0.3, -0.7, 0, 0.8, 1, "a = 0 (linear denominator)"), mf::RationalCase::Log);
  EXPECT_EQ(check(0.3, -0.7, 1, 2, 1, "exact double root (s+1)^2"), mf::RationalCase::DoubleRoot);
  EXPECT_EQ(check(0.3, -0.7, 4, -4, 1.5, "complex roots, 2c + b < 0"), mf::RationalCase::Atan);
  EXPECT_EQ(check(1.1, 0.2, -0.5, 0.1, 1, "a < 0, roots on both sides"), mf::RationalCase::Log);
  EXPECT_EQ(check(1.1, 0.2, 1e-3, 1e-2, 1, "tiny variation"), mf::RationalCase::Series);
  EXPECT_EQ(check(0, 0, 0.5, 0.5, 1, "zero numerator"), mf::RationalCase::Series);
  // Random SPD segments G(s) = A + s D (det is the denominator), across scales of D.
  for (int it = 0; it < 20000; ++it) {
    auto randSym = [&](double s) {
      Mat2 L;
      L << s * U(rng), s * U(rng), 0, s * U(rng);
      L(1, 0) = L(0, 1);
      return L;
    };
    const Mat2 A = mf::expSym(randSym(1.5));
    const Mat2 B = mf::expSym(randSym(1.5));
    const double t = std::pow(10.0, -3 * std::abs(U(rng)));  // D scale from 1e-3 to 1
    const Mat2 D = t * (B - A);                              // A + sD stays SPD on [0,1] (convexity)
    const double a = D.determinant();
    const double b = A(0, 0) * D(1, 1) + A(1, 1) * D(0, 0) - A(0, 1) * D(1, 0) - A(1, 0) * D(0, 1);
    const double c = A.determinant();
    if (minQ(a, b, c) < 1e-2 * c) continue;  // keep the reference quadrature trustworthy
    check(U(rng), U(rng), a, b, c, "random SPD segment");
  }
  // Near-double roots from both sides: Q = (s + 1)² ± ε.
  for (double eps : {1e-9, 1e-6, 1e-4, 1e-2, 5e-2}) {
    check(0.4, 0.9, 1, 2, 1 + eps, "near double root, complex");
    check(0.4, 0.9, 1, 2, 1 - eps, "near double root, real");
  }
  for (int k = 0; k < mf::kRationalCaseCount; ++k) EXPECT_GT(hits[k], 0) << "case " << k << " never exercised";
}

TEST(RationalIntegral, RefusesADenominatorThatVanishesOnTheInterval) {
  EXPECT_TRUE(std::isnan(mf::integrateRational(1, 1, 1, -1, 0.1).value));  // roots in (0, 1)
  EXPECT_TRUE(std::isnan(mf::integrateRational(1, 1, 0, 1, 0).value));     // c = 0
  EXPECT_TRUE(std::isnan(mf::integrateRational(1, 1, 0, -2, 1).value));    // Q(1) < 0
}

// Eq. 11 / App. A: along a segment in a triangle with a linear G field, the coordinates of a
// parallel-transported vector in the frame B̄ G⁻¹ turn by ∫ ω₁₂. Checked against the ODE
// dV^k/ds = −Γ^k_ij V^i γ̇^j of the Levi-Civita connection of g = G(x)² (RK4, 4000 steps: error
// ~ (1/4000)⁴ · |Γ d|⁴ ≪ 1e-10), independently of the sign conventions of the derivation.
TEST(RationalIntegral, Eq11RotationMatchesLeviCivitaParallelTransport) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  int checked = 0;
  for (int trial = 0; trial < 30; ++trial) {
    // Linear G field: G(x) = G0 + Gu x + Gv y, SPD on the segment from p to q.
    auto randSpd = [&](double s) {
      Mat2 L;
      L << s * U(rng), s * U(rng), 0, s * U(rng);
      L(1, 0) = L(0, 1);
      return mf::sqrtExpSym(L);
    };
    const Vec2 p(U(rng), U(rng)), q(U(rng), U(rng));
    const Mat2 Gp = randSpd(1.0), Gq = randSpd(1.0);
    const Vec2 d = q - p;
    // Any constant gradient with Gu d_x + Gv d_y = Gq − Gp; add a random component along d⊥.
    const Vec2 dperp(-d.y(), d.x());
    const Mat2 E = randSpd(0.5) - Mat2::Identity();
    const Mat2 Gu = (Gq - Gp) * d.x() / d.squaredNorm() + E * dperp.x();
    const Mat2 Gv = (Gq - Gp) * d.y() / d.squaredNorm() + E * dperp.y();
    auto Gat = [&](const Vec2& x) { return Mat2(Gp + Gu * (x.x() - p.x()) + Gv * (x.y() - p.y())); };

    // Closed form of App. A.
    const Vec2 w(Gv(0, 0) - Gu(1, 0), Gv(0, 1) - Gu(1, 1));
    const Mat2 A = Gp, D = Gq - Gp;
    const double n = w.dot(A * d), m = w.dot(D * d);
    const double a = D.determinant();
    const double b = A(0, 0) * D(1, 1) + A(1, 1) * D(0, 0) - A(0, 1) * D(1, 0) - A(1, 0) * D(0, 1);
    const double c = A.determinant();
    const double closed = mf::integrateRational(m, n, a, b, c).value;

    // Christoffel symbols of g = G², ∂_l g = G_l G + G G_l.
    auto transportRate = [&](const Vec2& x, const Vec2& V) {
      const Mat2 G = Gat(x), g = G * G, ginv = g.inverse();
      const Mat2 dg[2] = {Gu * G + G * Gu, Gv * G + G * Gv};
      Vec2 r = Vec2::Zero();
      for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) {
            double gamma = 0;
            for (int l = 0; l < 2; ++l) gamma += 0.5 * ginv(k, l) * (dg[i](l, j) + dg[j](l, i) - dg[l](i, j));
            r[k] -= gamma * V[i] * d[j];
          }
      return r;
    };
    Vec2 V = Gp.inverse() * Vec2(1, 0);  // the first vector of the frame at p
    const int steps = 4000;
    const double h = 1.0 / steps;
    for (int s = 0; s < steps; ++s) {
      const Vec2 x = p + (s * h) * d;
      const Vec2 k1 = transportRate(x, V);
      const Vec2 k2 = transportRate(x + 0.5 * h * d, V + 0.5 * h * k1);
      const Vec2 k3 = transportRate(x + 0.5 * h * d, V + 0.5 * h * k2);
      const Vec2 k4 = transportRate(x + h * d, V + h * k3);
      V += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    const Vec2 y = Gq * V;  // frame coordinates at q
    const double ode = std::atan2(y.y(), y.x());
    // Parallel transport preserves the g-length: |y| stays 1.
    EXPECT_NEAR(y.norm(), 1.0, 1e-9);
    EXPECT_NEAR(mf::wrapAngle(closed - ode), 0.0, 1e-9) << "trial " << trial << " closed " << closed;
    ++checked;
  }
  EXPECT_EQ(checked, 30);
}

}  // namespace
