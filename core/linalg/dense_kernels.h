// Dense kernels of the supernodal Cholesky (supernodal_cholesky.h): the update product C −= A·Bᴴ
// of one supernode's rows into another's, and the Cholesky factorisation of a supernode's panel
// (its diagonal block L_D L_Dᴴ and the rows below, X := X·L_D⁻ᴴ). Real and complex (Hermitian).
//
// Why our own: Eigen 3.4's blocked kernels are built for the compile-time instruction set only — SSE2
// natively (the project builds without -mavx for portability) and scalar in wasm (Eigen has no wasm
// SIMD path). These are register-blocked products in GCC/Clang vector extensions, in the style of
// K. Goto and R. van de Geijn, "Anatomy of high-performance matrix multiplication" (ACM TOMS 34,
// 2008): packed slivers of A (MR rows) and B (NR columns), an MR×NR block of accumulators, cache
// blocks of KC inner indices and MC rows. The source is compiled twice in dense_kernels.cpp: for the
// baseline instruction set (SSE2 on x86-64; simd128 in wasm) and, on x86-64, for AVX2 + FMA, chosen at
// run time by bestIsa(). The panel Cholesky is the recursive (right-looking) algorithm — factor the
// left half, update the right half with one product, factor the right half — whose work is nearly all
// in the product; rounding is that of the column-wise algorithm up to the order of the sums
// (|ΔA| ≤ γ_{n+1}|L||Lᴴ|, Higham, "Accuracy and stability of numerical algorithms", Thm 10.3).
//
// Storage: column-major with leading dimensions (lda ≥ rows); std::complex<double> as (re, im) pairs.
// These functions touch no Eigen header, so the two compilations share no inline code.
#pragma once
#include <complex>
#include <functional>

namespace mf {
namespace dense {

// Instruction sets the kernels are compiled for.
enum class Isa {
  Baseline,  // what the whole project is compiled for (SSE2 on x86-64, simd128 or scalar in wasm)
  Avx2Fma,   // x86-64 AVX2 with fused multiply-add, used when the CPU reports both
};

bool isaAvailable(Isa isa);  // compiled in and supported by this CPU
Isa bestIsa();               // the fastest available (Avx2Fma when available, else Baseline)
const char* isaName(Isa isa);

// C(i, j) −= Σ_l A(i, l)·conj(B(j, l)) for 0 ≤ i < m, 0 ≤ j < n (A is m×k, B is n×k, C is m×n).
// lowerOnly: only the entries with i ≥ j are needed; blocks wholly above the diagonal are skipped
// (others there may or may not be written). An unavailable isa runs as Baseline.
void gemmSubNH(Isa isa, int m, int n, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc,
               bool lowerOnly);
void gemmSubNH(Isa isa, int m, int n, int k, const std::complex<double>* A, int lda, const std::complex<double>* B,
               int ldb, std::complex<double>* C, int ldc, bool lowerOnly);

// Cholesky of the m×n panel P (m ≥ n, leading dimension ld): its top n×n block D = L_D L_Dᴴ in place
// (lower triangle, real positive diagonal; the strict upper triangle is not referenced) and the rows
// below overwritten by X·L_D⁻ᴴ. Returns −1, or the first column whose pivot is not positive (P is then
// partly overwritten).
int panelCholesky(Isa isa, int m, int n, double* P, int ld);
int panelCholesky(Isa isa, int m, int n, std::complex<double>* P, int ld);

// panelCholesky with its larger products split by columns in two halves, which inHalves runs (one
// after the other, or at once on two threads); the panel gets the same values as from panelCholesky.
using InHalves = std::function<void(const std::function<void()>&, const std::function<void()>&)>;
// The column c that halves the entries of a lower trapezoid of `rows` rows and `cols` columns (column
// j holds rows − j): columns [0, c) hold about as many as [c, cols). 0 when there is nothing to split.
int halvingColumn(int rows, int cols);
int panelCholeskyInHalves(Isa isa, int m, int n, double* P, int ld, const InHalves& inHalves);
int panelCholeskyInHalves(Isa isa, int m, int n, std::complex<double>* P, int ld, const InHalves& inHalves);

// The triangular solves of one supernode's panel P (m×n, as left by panelCholesky), one right-hand
// side, v holding the panel's m rows:
//   forwardSolve:  on entry v = (b, 0); on exit v = (L_D⁻¹ b, −X L_D⁻¹ b) (scatter-add the second part);
//   backwardSolve: on entry v = (y, x_below); on exit the first n entries are L_D⁻ᴴ (y − Xᴴ x_below).
void forwardSolve(Isa isa, int m, int n, const double* P, int ld, double* v);
void forwardSolve(Isa isa, int m, int n, const std::complex<double>* P, int ld, std::complex<double>* v);
void backwardSolve(Isa isa, int m, int n, const double* P, int ld, double* v);
void backwardSolve(Isa isa, int m, int n, const std::complex<double>* P, int ld, std::complex<double>* v);

}  // namespace dense
}  // namespace mf
