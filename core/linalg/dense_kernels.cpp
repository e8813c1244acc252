#include "core/linalg/dense_kernels.h"

#include <vector>

#if defined(__x86_64__) && !defined(__EMSCRIPTEN__) && (defined(__GNUC__) || defined(__clang__))
#define MF_DENSE_HAVE_AVX2 1
#include <immintrin.h>
#endif

namespace mf {
namespace dense {

namespace {
// Cache blocks: a packed block of A (kMC rows × kKC inner indices, 196 kB complex) stays in L2 and
// an NR-column sliver of B (6 kB complex) in L1 while the kernel sweeps the block. kMC is a multiple
// of every register block's row count.
constexpr int kKC = 128;
constexpr int kMC = 96;
// Panels of at most this many columns are factorised column by column (their work is a fraction
// kNB / n of the blocked product's).
constexpr int kNB = 16;
constexpr std::size_t kWorkDoubles = 2 * (static_cast<std::size_t>(kMC) * kKC + 3 * kKC) + 64;

double* workspace() {
  thread_local std::vector<double> work(kWorkDoubles);
  return work.data();
}
}  // namespace

// ---------------------------------------------------------------- baseline: the project's own flags
// In wasm the baseline kernels use 128-bit SIMD (simd128: node ≥ 16.4, Chrome ≥ 91, Firefox ≥ 89,
// Safari ≥ 16.4), enabled here for these functions only; elsewhere the vectors are the target's own.
#if defined(__EMSCRIPTEN__) && defined(__clang__) && !defined(__wasm_simd128__)
#define MF_DENSE_WASM_SIMD 1
#pragma clang attribute push(__attribute__((target("simd128"))), apply_to = function)
#endif
namespace baseline {
typedef double V __attribute__((vector_size(16)));
constexpr int VL = 2;
#define MF_FMA(a, b, c) ((a) * (b) + (c))
#define MF_SWAP(v) __builtin_shufflevector((v), (v), 1, 0)
#define MF_SIGN (V{1.0, -1.0})
#include "core/linalg/dense_kernels_impl.inc"
#undef MF_FMA
#undef MF_SWAP
#undef MF_SIGN
}  // namespace baseline
#ifdef MF_DENSE_WASM_SIMD
#pragma clang attribute pop
#endif

// ---------------------------------------------------------------- x86-64 AVX2 + FMA
#ifdef MF_DENSE_HAVE_AVX2
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#endif
namespace avx2 {
typedef __m256d V;
constexpr int VL = 4;
#define MF_FMA(a, b, c) _mm256_fmadd_pd((a), (b), (c))
#define MF_SWAP(v) __builtin_shufflevector((v), (v), 1, 0, 3, 2)
#define MF_SIGN (V{1.0, -1.0, 1.0, -1.0})
#include "core/linalg/dense_kernels_impl.inc"
#undef MF_FMA
#undef MF_SWAP
#undef MF_SIGN
}  // namespace avx2
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif

bool isaAvailable(Isa isa) {
  switch (isa) {
    case Isa::Baseline:
      return true;
    case Isa::Avx2Fma:
#ifdef MF_DENSE_HAVE_AVX2
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
      return false;
#endif
  }
  return false;
}

Isa bestIsa() {
  static const Isa best = isaAvailable(Isa::Avx2Fma) ? Isa::Avx2Fma : Isa::Baseline;
  return best;
}

const char* isaName(Isa isa) { return isa == Isa::Avx2Fma ? "avx2+fma" : "baseline"; }

#ifdef MF_DENSE_HAVE_AVX2
namespace {
bool useAvx2(Isa isa) { return isa == Isa::Avx2Fma && isaAvailable(Isa::Avx2Fma); }
}  // namespace
#endif

void gemmSubNH(Isa isa, int m, int n, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc,
               bool lowerOnly) {
  if (m <= 0 || n <= 0 || k <= 0) return;
#ifdef MF_DENSE_HAVE_AVX2
  if (useAvx2(isa)) return avx2::gemmReal(m, n, k, A, lda, B, ldb, C, ldc, lowerOnly, workspace());
#endif
  baseline::gemmReal(m, n, k, A, lda, B, ldb, C, ldc, lowerOnly, workspace());
}

void gemmSubNH(Isa isa, int m, int n, int k, const std::complex<double>* A, int lda, const std::complex<double>* B,
               int ldb, std::complex<double>* C, int ldc, bool lowerOnly) {
  if (m <= 0 || n <= 0 || k <= 0) return;
  // std::complex<double> is laid out as double[2] (C++ [complex.numbers]/4).
  const double* a = reinterpret_cast<const double*>(A);
  const double* b = reinterpret_cast<const double*>(B);
  double* c = reinterpret_cast<double*>(C);
#ifdef MF_DENSE_HAVE_AVX2
  if (useAvx2(isa)) return avx2::gemmComplex(m, n, k, a, lda, b, ldb, c, ldc, lowerOnly, workspace());
#endif
  baseline::gemmComplex(m, n, k, a, lda, b, ldb, c, ldc, lowerOnly, workspace());
}

int panelCholesky(Isa isa, int m, int n, double* P, int ld) {
  if (n <= 0) return -1;
#ifdef MF_DENSE_HAVE_AVX2
  if (useAvx2(isa)) return avx2::panelReal(m, n, P, ld, workspace());
#endif
  return baseline::panelReal(m, n, P, ld, workspace());
}

int panelCholesky(Isa isa, int m, int n, std::complex<double>* P, int ld) {
  if (n <= 0) return -1;
  double* p = reinterpret_cast<double*>(P);
#ifdef MF_DENSE_HAVE_AVX2
  if (useAvx2(isa)) return avx2::panelComplex(m, n, p, ld, workspace());
#endif
  return baseline::panelComplex(m, n, p, ld, workspace());
}

namespace {
// panelReal/panelComplex's recursion (dense_kernels_impl.inc), with each product of at least
// kHalvesMinWork multiply-adds (~40 µs; a hand-off to another thread costs ~10 µs) split by columns
// into two halves for inHalves. A product's entries are the same sums however its columns are
// sliced, so the panel ends with the values panelCholesky gives (its strict upper triangle, which
// nothing reads, aside).
constexpr double kHalvesMinWork = 1e6;
template <typename Scalar>
int panelInHalves(Isa isa, int m, int n, Scalar* P, int ld, const InHalves& inHalves) {
  if (n <= kNB) return panelCholesky(isa, m, n, P, ld);
  const int n1 = (n / 2 + 3) & ~3;
  const int rows = m - n1, cols = n - n1;
  // This level's product is the largest of the recursion below it: when it is not split, none is.
  if (static_cast<double>(rows) * cols * n1 < kHalvesMinWork) return panelCholesky(isa, m, n, P, ld);
  int bad = panelInHalves(isa, m, n1, P, ld, inHalves);
  if (bad >= 0) return bad;
  Scalar* P22 = P + static_cast<long>(n1) * ld + n1;
  // P22 −= P21 P21ᴴ, lower part.
  const int cut = halvingColumn(rows, cols);
  if (cut == 0) {
    gemmSubNH(isa, rows, cols, n1, P + n1, ld, P + n1, ld, P22, ld, true);
  } else {
    inHalves([&] { gemmSubNH(isa, rows, cut, n1, P + n1, ld, P + n1, ld, P22, ld, true); },
             [&] {
               gemmSubNH(isa, rows - cut, cols - cut, n1, P + n1 + cut, ld, P + n1 + cut, ld,
                         P22 + static_cast<long>(cut) * ld + cut, ld, true);
             });
  }
  bad = panelInHalves(isa, rows, cols, P22, ld, inHalves);
  return bad >= 0 ? bad + n1 : -1;
}
}  // namespace

int halvingColumn(int rows, int cols) {
  const double half = 0.5 * (static_cast<double>(rows) * cols - 0.5 * static_cast<double>(cols) * (cols - 1));
  int cut = 0;
  for (double sum = 0; cut < cols - 1 && sum + (rows - cut) <= half; ++cut) sum += rows - cut;
  return cut;
}

int panelCholeskyInHalves(Isa isa, int m, int n, double* P, int ld, const InHalves& inHalves) {
  return n <= 0 ? -1 : panelInHalves(isa, m, n, P, ld, inHalves);
}
int panelCholeskyInHalves(Isa isa, int m, int n, std::complex<double>* P, int ld, const InHalves& inHalves) {
  return n <= 0 ? -1 : panelInHalves(isa, m, n, P, ld, inHalves);
}

void forwardSolve(Isa isa, int m, int n, const double* P, int ld, double* v) {
#ifdef MF_DENSE_HAVE_AVX2
  if (useAvx2(isa)) return avx2::forwardReal(m, n, P, ld, v);
#endif
  baseline::forwardReal(m, n, P, ld, v);
}
void forwardSolve(Isa isa, int m, int n, const std::complex<double>* P, int ld, std::complex<double>* v) {
  const double* p = reinterpret_cast<const double*>(P);
  double* w = reinterpret_cast<double*>(v);
#ifdef MF_DENSE_HAVE_AVX2
  if (useAvx2(isa)) return avx2::forwardComplex(m, n, p, ld, w);
#endif
  baseline::forwardComplex(m, n, p, ld, w);
}
void backwardSolve(Isa isa, int m, int n, const double* P, int ld, double* v) {
#ifdef MF_DENSE_HAVE_AVX2
  if (useAvx2(isa)) return avx2::backwardReal(m, n, P, ld, v);
#endif
  baseline::backwardReal(m, n, P, ld, v);
}
void backwardSolve(Isa isa, int m, int n, const std::complex<double>* P, int ld, std::complex<double>* v) {
  const double* p = reinterpret_cast<const double*>(P);
  double* w = reinterpret_cast<double*>(v);
#ifdef MF_DENSE_HAVE_AVX2
  if (useAvx2(isa)) return avx2::backwardComplex(m, n, p, ld, w);
#endif
  baseline::backwardComplex(m, n, p, ld, w);
}

}  // namespace dense
}  // namespace mf
