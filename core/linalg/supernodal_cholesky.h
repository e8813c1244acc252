// SupernodalCholesky: sparse Cholesky factorisation P A Pᵀ = L Lᴴ of a Hermitian (real: symmetric)
// positive definite matrix, for the large solves of the field, metric and parameterization stages.
//
// Why our own: Eigen's SimplicialLDLT works one column at a time; on the 268k-unknown field system of
// igea it spends seconds in scalar loops. Grouping columns with (nearly) the same row structure into
// supernodes turns the work into dense panel products that Eigen's blocked kernels do several times
// faster, natively and in wasm alike. The method is the classical left-looking supernodal Cholesky:
//   * ordering: approximate minimum degree (Eigen's AMDOrdering) followed by a postorder of the
//     elimination tree, so that every supernode is a contiguous range of columns;
//   * symbolic analysis: elimination tree and column counts by row subtrees (J. W. H. Liu, "The role
//     of elimination trees in sparse factorization", SIAM J. Matrix Anal. Appl. 11, 1990), fundamental
//     supernodes merged with their parent when few explicit zeros result ("relaxed" amalgamation,
//     C. Ashcraft and R. Grimes, "The influence of relaxed supernode partitions on the multifrontal
//     method", ACM TOMS 15, 1989);
//   * numeric factorisation: each supernode's dense panel (its rows × its columns) receives the
//     entries of A, then the updates L_K L_Kᴴ of every earlier supernode K with rows in its columns
//     (one dense product per pair), then a dense Cholesky of its diagonal block and a triangular
//     solve for the rows below.
// analyzePattern() once per sparsity pattern, factorize() per set of values (it checks the pattern
// is the analysed one), solve() any number of times. Only the lower triangle of A is read (entries
// with row >= column); the upper triangle may be stored or not.
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <complex>
#include <vector>

#include "core/common/status.h"

namespace mf {

template <typename Scalar>
class SupernodalCholesky {
 public:
  using SparseMatrix = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  // Ordering and symbolic factorisation of A's pattern (its values are not read).
  Status analyzePattern(const SparseMatrix& A);
  // Numeric factorisation; A must have the pattern given to analyzePattern. Fails (InvalidInput)
  // when A is not numerically positive definite, naming the column.
  Status factorize(const SparseMatrix& A);
  Status compute(const SparseMatrix& A) {
    Status s = analyzePattern(A);
    return s.ok() ? factorize(A) : s;
  }
  // x with A x = b. Requires a successful factorize(); b.size() must equal rows().
  Vector solve(const Vector& b) const;

  int rows() const { return n_; }
  bool factorized() const { return factorized_; }
  long storedEntries() const { return static_cast<long>(values_.size()); }  // panel entries incl. explicit zeros
  int supernodes() const { return static_cast<int>(superFirst_.size()) - 1; }

 private:
  int n_ = 0;
  std::vector<int> iperm_;        // iperm_[k]: original index of the k-th pivot
  std::vector<int> superFirst_;   // supernode s holds columns [superFirst_[s], superFirst_[s + 1])
  std::vector<int> superOf_;      // column → its supernode
  std::vector<int> rowStart_;     // rows of s: rowIndex_[rowStart_[s] .. rowStart_[s + 1]), its own columns first
  std::vector<int> rowIndex_;
  std::vector<long> panelStart_;  // s's panel (rows × columns, column-major) starts at values_[panelStart_[s]]
  std::vector<long> scatter_;     // per stored entry of A: 2·(position in values_) + (1 if conjugated), or −1 if upper
  std::vector<int> patternOuter_, patternInner_;  // A's pattern, to check factorize() gets the same one
  std::vector<Scalar> values_;
  bool analyzed_ = false;
  bool factorized_ = false;
};

extern template class SupernodalCholesky<double>;
extern template class SupernodalCholesky<std::complex<double>>;

}  // namespace mf
