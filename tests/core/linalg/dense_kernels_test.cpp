// Dense kernels (dense_kernels.h) against long-double references, for every instruction set this
// CPU runs (so the baseline path is exercised on an AVX2 machine too), with the sizes chosen to hit
// every edge: partial register blocks, several cache blocks in rows (> kMC = 96) and inner indices
// (> kKC = 128), leading dimensions larger than the rows, and the recursion of the panel Cholesky.
//
// Tolerances are the componentwise rounding bounds with u = 2⁻⁵³ and γ_k = k u / (1 − k u):
//   * product: each real entry c − Σ_l a_l b_l, summed in any order (with or without FMA), is within
//     γ_{k+1} (|c| + Σ |a_l||b_l|) (Higham, "Accuracy and stability", §3.1). A complex entry's real
//     and imaginary parts are each a real sum of 2k products plus c, and |ar br| + |ai bi| ≤ |a||b|
//     (Cauchy–Schwarz), so each part is within γ_{2k+1} (|c| + Σ |a_l||b_l|).
//   * Cholesky: L Lᴴ = A + ΔA with |ΔA| ≤ γ_{n+1} |L||Lᴴ| for any order of the inner products
//     (Higham Thm 10.3), and the rows below, X L_Dᴴ = B + ΔB with |ΔB| ≤ γ_n |X||L_Dᴴ| (Thm 8.5);
//     γ_{n+1} covers both. Complex: the parts of each inner product are real sums of 2n terms, and one
//     more rounding for the division/square root, hence γ_{2n+2}.
// The references are computed in double by the plain column-wise loops, themselves within the same
// bound of the exact value, so the kernels and references differ by at most twice the bound (long
// double would be software-emulated in wasm, where these tests also run).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "core/linalg/dense_kernels.h"

namespace mf {
namespace {

using Complex = std::complex<double>;
using dense::Isa;

double gamma(int k) {
  const double u = std::numeric_limits<double>::epsilon() / 2;
  return k * u / (1 - k * u);
}

std::vector<Isa> availableIsas() {
  std::vector<Isa> isas{Isa::Baseline};
  if (dense::isaAvailable(Isa::Avx2Fma)) isas.push_back(Isa::Avx2Fma);
  return isas;
}

template <typename T>
std::vector<T> randomMatrix(int rows, int cols, int ld, std::mt19937& rng) {
  std::normal_distribution<double> g;
  std::vector<T> a(static_cast<std::size_t>(ld) * cols);
  for (auto& x : a) {
    if constexpr (std::is_same_v<T, Complex>) x = Complex(g(rng), g(rng));
    else x = g(rng);
  }
  return a;
}

double conjL(double x) { return x; }
Complex conjL(Complex x) { return std::conj(x); }
template <typename T>
using Wide = T;
template <typename T>
T widen(T x) {
  return x;
}
// Both the kernel and the reference are within the bound of the exact value.
constexpr double kTwoRoundings = 2.0;

// C −= A Bᴴ for every isa, against the column-wise product within twice the γ bound above.
template <typename T>
void checkProduct(int m, int n, int k, bool lowerOnly, unsigned seed) {
  std::mt19937 rng(seed);
  const int lda = m + 3, ldb = n + 1, ldc = m + 2;
  const auto A = randomMatrix<T>(m, k, lda, rng), B = randomMatrix<T>(n, k, ldb, rng),
             C0 = randomMatrix<T>(m, n, ldc, rng);
  const bool complex = std::is_same_v<T, Complex>;
  const double g = complex ? gamma(2 * k + 1) : gamma(k + 1);
  for (const Isa isa : availableIsas()) {
    std::vector<T> C = C0;
    dense::gemmSubNH(isa, m, n, k, A.data(), lda, B.data(), ldb, C.data(), ldc, lowerOnly);
    double worst = 0;  // largest error / bound
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < m; ++i) {
        Wide<T> exact = widen(C0[i + j * ldc]);
        double magnitude = std::abs(C0[i + j * ldc]);  // the bound's own rounding is O(k u) relative: negligible
        for (int l = 0; l < k; ++l) {
          exact -= widen(A[i + l * lda]) * conjL(widen(B[j + l * ldb]));
          magnitude += std::abs(A[i + l * lda]) * std::abs(B[j + l * ldb]);
        }
        const T got = C[i + j * ldc];
        if (lowerOnly && i < j && got == C0[i + j * ldc]) continue;  // above the diagonal: may be left alone
        const double bound = g * magnitude;
        double error;
        if constexpr (std::is_same_v<T, Complex>)
          error = std::max(std::abs(double(exact.real() - got.real())), std::abs(double(exact.imag() - got.imag())));
        else error = std::abs(double(exact - got));
        worst = std::max(worst, error / bound);
      }
    EXPECT_LE(worst, kTwoRoundings) << dense::isaName(isa) << " m=" << m << " n=" << n << " k=" << k << " lower=" << lowerOnly;
    // The columns beyond n and the padding rows beyond m are not touched.
    for (int j = 0; j < n; ++j)
      for (int i = m; i < ldc; ++i) EXPECT_EQ(C[i + j * ldc], C0[i + j * ldc]);
  }
}

TEST(DenseKernels, RealProductWithinRoundingBound) {
  for (bool lower : {false, true}) {
    checkProduct<double>(1, 1, 1, lower, 1);
    checkProduct<double>(7, 5, 3, lower, 2);
    checkProduct<double>(37, 13, 29, lower, 3);
    checkProduct<double>(203, 61, 300, lower, 4);  // several kMC row blocks and kKC inner blocks
  }
}

TEST(DenseKernels, ComplexProductWithinRoundingBound) {
  for (bool lower : {false, true}) {
    checkProduct<Complex>(1, 1, 1, lower, 5);
    checkProduct<Complex>(6, 4, 5, lower, 6);
    checkProduct<Complex>(41, 17, 23, lower, 7);
    checkProduct<Complex>(197, 50, 260, lower, 8);
  }
}

template <typename T>
T conjugate(T x) {
  if constexpr (std::is_same_v<T, Complex>) return std::conj(x);
  else return x;
}

// The lower triangle of an m×n panel of a random Hermitian positive definite matrix, G Gᴴ + n I with
// G m×n Gaussian (κ of a few), leading dimension ld; the rest zero.
template <typename T>
std::vector<T> hpdPanel(int m, int n, int ld, std::mt19937& rng) {
  const auto G = randomMatrix<T>(m, n, m, rng);
  std::vector<T> P(static_cast<std::size_t>(ld) * n, T(0));
  for (int j = 0; j < n; ++j)
    for (int i = j; i < m; ++i) {
      T s(0);
      for (int l = 0; l < n; ++l) s += G[i + l * m] * conjugate(G[j + l * m]);
      P[i + j * ld] = s + (i == j ? T(n) : T(0));
    }
  return P;
}

// Panel m×n of a random Hermitian positive definite matrix (G Gᴴ + n I, κ of a few): factorised by
// every isa; residuals of L_D L_Dᴴ = D and X L_Dᴴ = B within γ·|L||Lᴴ|.
template <typename T>
void checkPanel(int m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  const int ld = m + 1;
  const std::vector<T> P0 = hpdPanel<T>(m, n, ld, rng);
  const bool complex = std::is_same_v<T, Complex>;
  const double g = complex ? gamma(2 * n + 2) : gamma(n + 1);
  for (const Isa isa : availableIsas()) {
    std::vector<T> P = P0;
    ASSERT_EQ(dense::panelCholesky(isa, m, n, P.data(), ld), -1) << dense::isaName(isa);
    double worst = 0;
    for (int j = 0; j < n; ++j) {
      EXPECT_EQ(std::imag(Complex(P[j + j * ld])), 0.0);
      EXPECT_GT(std::real(Complex(P[j + j * ld])), 0.0);
      for (int i = j; i < m; ++i) {
        Wide<T> product(0);
        double magnitude = 0;
        for (int l = 0; l <= j; ++l) {  // (L Lᴴ)(i, j) = Σ_{l ≤ j} L(i, l) conj(L(j, l))
          product += widen(P[i + l * ld]) * conjL(widen(P[j + l * ld]));
          magnitude += std::abs(P[i + l * ld]) * std::abs(P[j + l * ld]);
        }
        const Wide<T> diff = product - widen(P0[i + j * ld]);
        const double error = std::hypot(static_cast<double>(std::real(diff)), static_cast<double>(std::imag(diff)));
        worst = std::max(worst, error / (g * magnitude));
      }
    }
    // Complex: |·| of the error ≤ √2 × the bound per part.
    EXPECT_LE(worst, kTwoRoundings * (complex ? std::sqrt(2.0) : 1.0)) << dense::isaName(isa) << " m=" << m << " n=" << n;
  }
}

TEST(DenseKernels, RealPanelCholeskyWithinRoundingBound) {
  checkPanel<double>(1, 1, 11);
  checkPanel<double>(10, 10, 12);
  checkPanel<double>(70, 33, 13);    // one level of recursion
  checkPanel<double>(260, 150, 14);  // several, with products over kMC and kKC blocks
}

TEST(DenseKernels, ComplexPanelCholeskyWithinRoundingBound) {
  checkPanel<Complex>(1, 1, 15);
  checkPanel<Complex>(12, 9, 16);
  checkPanel<Complex>(75, 40, 17);
  checkPanel<Complex>(230, 140, 18);
}

// Panel solves on a factorised panel: forward v = (b, 0) → (y, z) with L_D y = b and z = −X y, backward
// v = (y, x_b) → w with L_Dᴴ w = y − Xᴴ x_b. Each computed entry is one inner product over a panel
// column or row and a division by the pivot, so its residual is within γ_{len+1}·Σ|L||·| over that
// column or row (Higham Lemma 8.4); complex parts are real sums of twice as many terms, and |·| of
// the complex error is at most √2 times the per-part bound.
template <typename T>
void checkPanelSolves(int m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<T> P = hpdPanel<T>(m, n, m, rng);
  const bool complex = std::is_same_v<T, Complex>;
  const double factor = complex ? std::sqrt(2.0) : 1.0;
  const auto b = randomMatrix<T>(m, 1, m, rng);
  for (const Isa isa : availableIsas()) {
    std::vector<T> L = P;
    ASSERT_EQ(dense::panelCholesky(isa, m, n, L.data(), m), -1);
    std::vector<T> v(m, T(0));
    std::copy(b.begin(), b.begin() + n, v.begin());
    dense::forwardSolve(isa, m, n, L.data(), m, v.data());
    double worst = 0;
    for (int i = 0; i < m; ++i) {  // row i: Σ_{j ≤ min(i, n−1)} L_ij y_j = b_i (i < n), = −z_i (i ≥ n)
      Wide<T> sum = i < n ? -widen(b[i]) : widen(v[i]);
      double magnitude = 0;
      for (int j = 0; j <= std::min(i, n - 1); ++j) {
        sum += widen(L[i + j * m]) * widen(v[j]);
        magnitude += std::abs(L[i + j * m]) * std::abs(v[j]);
      }
      const double g = complex ? gamma(2 * n + 2) : gamma(n + 1);
      worst = std::max(worst, double(std::abs(sum)) / (factor * g * magnitude));
    }
    EXPECT_LE(worst, kTwoRoundings) << "forward " << dense::isaName(isa);
    std::vector<T> u(b.begin(), b.end());  // (y, x_b) = b
    dense::backwardSolve(isa, m, n, L.data(), m, u.data());
    worst = 0;
    for (int j = 0; j < n; ++j) {  // Σ_{i ≥ j} conj(L_ij) u_i = y_j, with u_i = x_b,i below the block
      Wide<T> sum = -widen(b[j]);
      double magnitude = 0;
      for (int i = j; i < m; ++i) {
        sum += conjL(widen(L[i + j * m])) * widen(u[i]);
        magnitude += std::abs(L[i + j * m]) * std::abs(u[i]);
      }
      const double g = complex ? gamma(2 * m + 2) : gamma(m + 1);
      worst = std::max(worst, double(std::abs(sum)) / (factor * g * magnitude));
    }
    EXPECT_LE(worst, kTwoRoundings) << "backward " << dense::isaName(isa);
    for (int i = n; i < m; ++i) EXPECT_EQ(u[i], b[i]);  // the rows below are read, not written
  }
}

TEST(DenseKernels, PanelSolvesWithinRoundingBound) {
  for (auto [m, n] : {std::pair{1, 1}, {9, 4}, {61, 37}, {130, 70}}) {
    checkPanelSolves<double>(m, n, 20 + m);
    checkPanelSolves<Complex>(m, n, 30 + m);
  }
}

// panelCholeskyInHalves gives panelCholesky's values exactly (the lower triangle; the strict upper
// one is not part of the result), whatever order the halves run in: here the second half first.
template <typename T>
void checkPanelInHalves(int m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  const std::vector<T> P0 = hpdPanel<T>(m, n, m, rng);
  for (const Isa isa : availableIsas()) {
    std::vector<T> serial = P0, halves = P0;
    ASSERT_EQ(dense::panelCholesky(isa, m, n, serial.data(), m), -1);
    int splits = 0;
    const dense::InHalves backwards = [&](const std::function<void()>& first, const std::function<void()>& second) {
      ++splits;
      second();
      first();
    };
    ASSERT_EQ(dense::panelCholeskyInHalves(isa, m, n, halves.data(), m, backwards), -1);
    EXPECT_GT(splits, 0) << "the products were not split";
    int differing = 0;
    for (int j = 0; j < n; ++j)
      for (int i = j; i < m; ++i) differing += serial[i + j * m] != halves[i + j * m];
    EXPECT_EQ(differing, 0) << dense::isaName(isa) << " m=" << m << " n=" << n;
  }
}

TEST(DenseKernels, PanelInHalvesGivesThePanelsValues) {
  checkPanelInHalves<double>(300, 300, 41);  // a square block: products inside the diagonal block
  checkPanelInHalves<double>(420, 150, 42);  // rows below as well
  checkPanelInHalves<Complex>(230, 230, 43);
  checkPanelInHalves<Complex>(400, 160, 44);
}

// A non-positive pivot is reported at its column, also past the recursion's splits.
TEST(DenseKernels, NonPositivePivotIsReportedAtItsColumn) {
  for (const Isa isa : availableIsas())
    for (int bad : {0, 5, 29, 47}) {
      const int n = 50;
      std::vector<double> P(n * n, 0.0);
      std::vector<Complex> Pc(n * n, Complex(0));
      for (int j = 0; j < n; ++j) {
        P[j + j * n] = j == bad ? -1.0 : 2.0;
        Pc[j + j * n] = j == bad ? Complex(0) : Complex(2.0);
      }
      EXPECT_EQ(dense::panelCholesky(isa, n, n, P.data(), n), bad) << dense::isaName(isa);
      EXPECT_EQ(dense::panelCholesky(isa, n, n, Pc.data(), n), bad) << dense::isaName(isa);
    }
}

TEST(DenseKernels, DispatchPicksAnAvailableIsa) {
  EXPECT_TRUE(dense::isaAvailable(Isa::Baseline));
  EXPECT_TRUE(dense::isaAvailable(dense::bestIsa()));
#if defined(__x86_64__) && !defined(__EMSCRIPTEN__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) EXPECT_EQ(dense::bestIsa(), Isa::Avx2Fma);
#else
  EXPECT_EQ(dense::bestIsa(), Isa::Baseline);
#endif
}

}  // namespace
}  // namespace mf
