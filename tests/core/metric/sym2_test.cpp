// exp / log / sqrt of symmetric 2x2 matrices (metric.h, sym2.h): round trips and derivatives.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <random>

#include "core/metric/metric.h"
#include "core/metric/sym2.h"

namespace mf {
namespace {

Mat2 randomSym(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> U(-scale, scale);
  return sym2::fromAbc(U(rng), U(rng), U(rng));
}

// Reference exp by the eigen-decomposition (independent of the closed form under test).
Mat2 expByEigen(const Mat2& S) {
  Eigen::SelfAdjointEigenSolver<Mat2> es(S);
  return es.eigenvectors() * es.eigenvalues().array().exp().matrix().asDiagonal() *
         es.eigenvectors().transpose();
}

TEST(Sym2, ExpMatchesEigenDecomposition) {
  std::mt19937 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const double scale = i < 500 ? 3.0 : 1e-5;  // second half exercises the ρ → 0 series
    const Mat2 S = randomSym(rng, scale);
    const Mat2 E = expSym(S), R = expByEigen(S);
    // Both are accurate to a few ulps of ‖exp(S)‖ (≤ e^{2·3}); 1e-13 relative is ~500 ulps.
    EXPECT_LE((E - R).norm(), 1e-13 * R.norm()) << S;
  }
}

TEST(Sym2, LogExpRoundTrip) {
  std::mt19937 rng(2);
  for (int i = 0; i < 2000; ++i) {
    const double scale = (i % 4 == 0) ? 1e-6 : (i % 4 == 1) ? 1e-3 : 2.0;
    const Mat2 S = randomSym(rng, scale);
    const Mat2 L = logSym(expSym(S));
    // exp then log: conditioning of log near g is ~1, so the error is a few ulps of ‖S‖ + ε.
    EXPECT_LE((L - S).norm(), 1e-12 * (1 + S.norm())) << S;
    const Mat2 g = expSym(S);
    EXPECT_LE((expSym(logSym(g)) - g).norm(), 1e-12 * g.norm());
  }
}

TEST(Sym2, SqrtRoundTripAndSqrtExp) {
  std::mt19937 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Mat2 S = randomSym(rng, i % 2 ? 2.0 : 1e-6);
    const Mat2 g = expSym(S);
    const Mat2 G = sqrtSym(g);
    EXPECT_LE((G * G - g).norm(), 1e-12 * g.norm());
    EXPECT_LE((G - G.transpose()).norm(), 1e-15 * G.norm());
    EXPECT_GT(G.determinant(), 0);  // principal root: SPD
    EXPECT_LE((sqrtExpSym(S) - G).norm(), 1e-12 * G.norm());
  }
}

TEST(Sym2, BadInputGivesNaNNotGarbage) {
  Mat2 indefinite;
  indefinite << 1, 2, 2, 1;
  EXPECT_TRUE(logSym(indefinite).hasNaN());
  EXPECT_TRUE(sqrtSym(indefinite).hasNaN());
}

TEST(Sym2, ExpDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  const double h = 1e-5;
  for (int i = 0; i < 500; ++i) {
    // Include inputs near ρ = 0 where the series branch is taken.
    const Mat2 S = randomSym(rng, i % 3 == 0 ? 1e-4 : 1.5);
    const Vec2 u(U(rng), U(rng)), v(U(rng), U(rng));
    const sym2::QuadFormGrad qf = sym2::quadFormExp(S, u, v);
    EXPECT_NEAR(qf.value, u.dot(expSym(S) * v), 1e-13 * (1 + std::abs(qf.value)) * 10);
    Eigen::Vector3d x = sym2::toAbc(S);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      const double fd = (u.dot(expSym(sym2::fromAbc(xp)) * v) - u.dot(expSym(sym2::fromAbc(xm)) * v)) / (2 * h);
      // Central difference error h²/6·|f'''| with |f'''| ≤ ‖exp(S)‖·‖u‖‖v‖·(small const ≤ 8) since
      // each derivative of exp in (a,b,c) is bounded by ‖exp‖ (times 1 for Lipschitz of the
      // Fréchet derivative along a unit direction); plus round-off ε·|f|/h ≈ 2e-11·|f|.
      const double scale = expSym(S).norm() * u.norm() * v.norm();
      const double tol = (8 * h * h / 6 + 1e-10) * (1 + scale);
      EXPECT_NEAR(qf.grad[k], fd, tol) << "k=" << k << " S=" << S;
    }
  }
}

}  // namespace
}  // namespace mf
