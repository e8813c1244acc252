// SupernodalCholesky: sparse Cholesky factorisation P A Pᵀ = L Lᴴ of a Hermitian (real: symmetric)
// positive definite matrix, for the large solves of the field, metric and parameterization stages.
//
// Why our own: Eigen's SimplicialLDLT works one column at a time; on the 268k-unknown field system of
// igea it spends seconds in scalar loops. Grouping columns with (nearly) the same row structure into
// supernodes turns the work into dense panel products that Eigen's blocked kernels do several times
// faster, natively and in wasm alike. The method is the classical left-looking supernodal Cholesky:
//   * ordering: approximate minimum degree (Eigen's AMDOrdering), or on request nested dissection
//     (nested_dissection.h), followed by a postorder of the elimination tree, so that
//     every supernode is a contiguous range of columns;
//   * symbolic analysis: elimination tree and column counts by row subtrees (J. W. H. Liu, "The role
//     of elimination trees in sparse factorization", SIAM J. Matrix Anal. Appl. 11, 1990), fundamental
//     supernodes merged with their parent when few explicit zeros result ("relaxed" amalgamation,
//     C. Ashcraft and R. Grimes, "The influence of relaxed supernode partitions on the multifrontal
//     method", ACM TOMS 15, 1989);
//   * numeric factorisation: each supernode's dense panel (its rows × its columns) receives the
//     entries of A, then the updates L_K L_Kᴴ of every earlier supernode K with rows in its columns
//     (one dense product per pair), then a dense Cholesky of its diagonal block and a triangular
//     solve for the rows below — our register-blocked kernels (dense_kernels.h), chosen at run time
//     for the CPU's instruction set, rather than Eigen's SSE2-only (natively) or scalar (wasm) ones;
//   * natively, independent subtrees of the supernodal elimination tree are factorised on
//     CholeskyOptions::threads threads (std::thread) and the supernodes above them after the join;
//     each supernode applies its updates in increasing order of the updating supernode whatever the
//     thread count, so the factor is bitwise the same on 1 or 2 threads. The single-threaded wasm module runs one.
//   * above the subtrees, a large supernode is itself done in halves on two threads: its updates by
//     column slices, its panel's larger products by columns (dense::panelCholeskyInHalves) — each
//     entry the same sum as in the serial code, so the factor stays bitwise the same. This is what
//     the parameterization needs: its seam translations couple the seams densely, and minimum degree
//     orders them last, in one dense supernode (igea at 20k quads: about 2,700 columns, a third of
//     the factorisation's 19 GFlop; it and its updates were ~0.55 of the 0.64 s the factorisation took
//     on two threads). igea's system: 0.64 → 0.41–0.43 s per factorisation on two threads (one: 0.71 s).
//   * a refactorisation (factorize() again after a successful one) computes only the supernodes
//     whose panels hold changed entries of A and their ancestors, the others keeping their values:
//     bitwise the whole factorisation's factor, since a supernode's values depend only on its
//     entries and its descendants'. The parameterization's stiffening rounds change a few faces:
//     igea at 20k quads, 43–75 % of the work per round, its parameterization 5.8 → 5.45 s (5k quads:
//     5.3 → 4.8 s). When the change reaches 90 % of the work, the whole factor is computed.
// analyzePattern() once per sparsity pattern, factorize() per set of values (it checks the pattern
// is the analysed one), solve() any number of times (it keeps a work vector per calling thread between
// calls). Only the lower triangle of A is read (entries
// with row >= column); the upper triangle may be stored or not.
#pragma once
#include <algorithm>
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <complex>
#include <cstddef>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "core/common/types.h"

namespace mf {

// Allocator of the factor's panels: on Linux, blocks of 4 MB or more are aligned to 2 MB and marked
// for transparent huge pages, so the first touch of the (often several hundred MB) factor takes one
// page fault per 2 MB rather than per 4 kB — in a virtual machine the faults otherwise cost about a
// tenth of the factorisation. Elsewhere (wasm) it is std::allocator's plain new/delete.
void* allocateLarge(std::size_t bytes);
void deallocateLarge(void* p, std::size_t bytes) noexcept;
template <typename T>
struct LargeAllocator {
  using value_type = T;
  LargeAllocator() = default;
  template <typename U>
  LargeAllocator(const LargeAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(allocateLarge(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { deallocateLarge(p, n * sizeof(T)); }
  template <typename U>
  bool operator==(const LargeAllocator<U>&) const noexcept { return true; }
  template <typename U>
  bool operator!=(const LargeAllocator<U>&) const noexcept { return false; }
};

// Measured on the field systems of the shared meshes (bench_cholesky): our nested dissection saves
// 16 % of the factorisation flops on igea (coordinate bisection) but costs 2–5× more on dragon and
// skull, whose thin parts minimum degree exploits, so minimum degree is the default.
enum class CholeskyOrdering {
  MinimumDegree,     // approximate minimum degree (Eigen's AMDOrdering)
  NestedDissection,  // nestedDissectionOrdering with minimum degree on its leaves
};

struct CholeskyOptions {
  CholeskyOrdering ordering = CholeskyOrdering::MinimumDegree;  // fill-reducing ordering of analyzePattern
  bool wide_kernels = true;  // dense kernels for the widest instruction set the CPU has (dense_kernels.h: AVX2 + FMA on x86-64); false: the baseline build's
  int threads = 2;  // factorize() splits independent elimination subtrees over this many threads (1 in the single-threaded wasm module); the result does not depend on it
};

template <typename Scalar>
class SupernodalCholesky {
 public:
  using SparseMatrix = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  SupernodalCholesky() = default;
  explicit SupernodalCholesky(const CholeskyOptions& options) : options_(options) {}

  // Ordering and symbolic factorisation of A's pattern (its values are not read).
  Status analyzePattern(const SparseMatrix& A) { return analyze(A, nullptr); }
  // The same with a point per unknown (e.g. the face centroids of the field system): nested
  // dissection then cuts by coordinate bisection (nested_dissection.h), usually with shorter
  // separators than graph levels. Minimum-degree orderings ignore the points.
  Status analyzePattern(const SparseMatrix& A, const std::vector<Vec3>& coordinates) { return analyze(A, &coordinates); }
  // Numeric factorisation; A must have the pattern given to analyzePattern. Fails (InvalidInput)
  // when A is not numerically positive definite, naming the column.
  Status factorize(const SparseMatrix& A);
  Status compute(const SparseMatrix& A) {
    Status s = analyzePattern(A);
    return s.ok() ? factorize(A) : s;
  }
  // x with A x = b. Requires a successful factorize(); b.size() must equal rows(). The forward solve
  // skips the supernodes where the right-hand side is still zero (a unit vector is nonzero only on
  // its elimination-tree path): the result is bitwise the same, a unit vector's solve ~20 % cheaper
  // (160k-unknown grid: 10.0 → 8.2 ms). solveMany skips the same way.
  Vector solve(const Vector& b) const;
  // X with A X = B for several right-hand sides at once (the panels are read once per block of
  // columns, dense products instead of one triangular solve per column). Requires factorize().
  using DenseMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  DenseMatrix solveMany(const DenseMatrix& B) const;
  // solveMany's two halves, for low-rank corrections that need only L⁻¹ of a few sparse columns
  // (Woodbury's Uᵀ A⁻¹ U = (L⁻¹ΠU)ᵀ(L⁻¹ΠU) with the factorisation Π A Πᵀ = L Lᴴ): forwardMany(B) =
  // L⁻¹ Π B, its rows in pivot order (a sparse column stays zero off its elimination-tree paths, and
  // the supernodes it does not reach are skipped); backwardMany(Y) = Πᵀ L⁻ᴴ Y, rows in the original
  // order. backwardMany(forwardMany(B)) is solveMany(B), bitwise.
  DenseMatrix forwardMany(const DenseMatrix& B) const;
  DenseMatrix backwardMany(const DenseMatrix& Y) const;

  int rows() const { return n_; }
  bool factorized() const { return factorized_; }
  long storedEntries() const { return static_cast<long>(values_.size()); }  // panel entries incl. explicit zeros
  int supernodes() const { return static_cast<int>(superFirst_.size()) - 1; }
  long factorEntries() const { return factorEntries_; }  // nnz(L) of the ordering (its fill), without explicit zeros
  double factorFlops() const { return factorFlops_; }    // Σ_j nnz(L_{:,j})²: multiply-adds of the factorisation, up to lower-order terms
  bool nestedDissection() const { return nestedDissection_; }  // the ordering analyzePattern used
  int threadsUsed() const { return static_cast<int>(threadRanges_.size()); }  // threads factorize() runs on (1 when too little work)
  int splitSupernodes() const { return splitSupernodes_; }  // of the last factorize(): supernodes done in halves on two threads
  int refactorizedSupernodes() const { return refactorizedSupernodes_; }  // of the last factorize(): supernodes computed (all, or those a change reached)

 private:
  int maxSupernodeRows() const {  // the tallest panel: the scratch rows a solve needs
    int m = 0;
    for (int s = 0; s < supernodes(); ++s) m = std::max(m, rowStart_[s + 1] - rowStart_[s]);
    return m;
  }
  Status analyze(const SparseMatrix& A, const std::vector<Vec3>* coordinates);
  using RowMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  void forwardInPlace(RowMatrix& X) const;   // X ← L⁻¹ X (rows in pivot order)
  void backwardInPlace(RowMatrix& X) const;  // X ← L⁻ᴴ X

  int n_ = 0;
  std::vector<int> iperm_;        // iperm_[k]: original index of the k-th pivot
  std::vector<int> superFirst_;   // supernode s holds columns [superFirst_[s], superFirst_[s + 1])
  std::vector<int> superOf_;      // column → its supernode
  std::vector<int> rowStart_;     // rows of s: rowIndex_[rowStart_[s] .. rowStart_[s + 1]), its own columns first
  std::vector<int> rowIndex_;
  std::vector<long> panelStart_;  // s's panel (rows × columns, column-major) starts at values_[panelStart_[s]]
  std::vector<long> scatter_;     // per stored entry of A: 2·(position in values_) + (1 if conjugated), or −1 if upper
  std::vector<long> entryStart_;  // A's lower entries by supernode: entryOf_[entryStart_[s] .. entryStart_[s + 1]), increasing
  std::vector<long> entryOf_;
  std::vector<int> updaterStart_;  // s's updaters: updaters_[updaterStart_[s] .. updaterStart_[s + 1]), increasing K
  std::vector<std::pair<int, int>> updaters_;  // (K, K's first row in s's columns)
  std::vector<int> superParent_;   // the supernodal elimination tree (−1: a root)
  std::vector<double> superWork_;  // per supernode: Σ over its columns of (rows below)²
  std::vector<Scalar> previousValues_;  // A's values at the last successful factorize() (empty: none)
  std::vector<int> patternOuter_, patternInner_;  // A's pattern, to check factorize() gets the same one
  std::vector<Scalar, LargeAllocator<Scalar>> values_;
  std::vector<std::vector<std::pair<int, int>>> threadRanges_;  // per thread: supernode ranges [first, last) of its subtrees
  std::vector<int> topSupernodes_;  // factorised after the threads, in this order
  CholeskyOptions options_;
  long factorEntries_ = 0;
  int splitSupernodes_ = 0;
  int refactorizedSupernodes_ = 0;
  double factorFlops_ = 0;
  bool nestedDissection_ = false;
  bool analyzed_ = false;
  bool factorized_ = false;
};

extern template class SupernodalCholesky<double>;
extern template class SupernodalCholesky<std::complex<double>>;

}  // namespace mf
