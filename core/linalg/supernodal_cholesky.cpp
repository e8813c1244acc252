#include "core/linalg/supernodal_cholesky.h"
#include "core/common/half_worker.h"
#include "core/common/threads.h"

#include "core/linalg/dense_kernels.h"
#include "core/linalg/nested_dissection.h"

#include <Eigen/OrderingMethods>
#include <algorithm>
#include <exception>
#include <new>
#include <limits>
#include <numeric>
#include <string>
#include <cstdlib>
#if defined(__linux__) && !defined(__EMSCRIPTEN__)
#include <sys/mman.h>
#endif
#include <functional>
#include <optional>
#include <stdexcept>
#if MF_HAS_THREADS
#include <thread>
#endif

namespace mf {

namespace {

// Below this much work (multiply-adds, see the thread schedule) a second thread costs more than it saves.
constexpr double kParallelMinWork = 2e7;
// Updates from supernodes of at most this many columns use Eigen's unpacked lazy product, which needs
// no packing; the blocked kernel packs its operands first (a guess, not tuned: the blocked kernel wins
// on igea either way, the large supernodes carry the work).
constexpr int kSmallInner = 4;
// Supernodes above the subtrees whose panel factorisation takes at least this many multiply-adds
// (superWork_: Σ over its columns of (rows below)², about a millisecond) are done in two halves on two threads
// (factorize()). Below it the halves' hand-offs and repeated packing cost CPU for little wall time:
// fandisk's metric (18 factorisations) at 1e6 took 10 % more CPU and no less wall time.
constexpr double kSplitMinWork = 1.6e7;
// A refactorisation computes only the supernodes a change of A reaches (factorize()) while they carry
// at most this share of the work; above it, the whole factor (no bookkeeping for little gain).
constexpr double kPartialMaxShare = 0.9;

// Lower-triangular pattern of P A Pᵀ in compressed columns (row indices sorted, diagonal included).
struct LowerPattern {
  std::vector<int> colStart, row;
};

// Off-diagonal entries of row k of the permuted lower triangle (the columns c < k with C(k, c) != 0),
// i.e. the upper triangle by columns: what the elimination tree and the row subtrees walk.
struct RowPattern {
  std::vector<int> rowStart, col;
};

template <typename Matrix>
void permutedPatterns(const Matrix& A, const std::vector<int>& perm, LowerPattern& lower, RowPattern& rows) {
  const int n = static_cast<int>(A.rows());
  std::vector<int> lowerCount(n, 0), rowCount(n, 0);
  auto visit = [&](auto&& f) {
    for (int j = 0; j < n; ++j)
      for (typename Matrix::InnerIterator it(A, j); it; ++it) {
        const int i = static_cast<int>(it.row());
        if (i < j) continue;
        const int a = perm[i], b = perm[j];
        f(std::max(a, b), std::min(a, b));
      }
  };
  visit([&](int r, int c) {
    ++lowerCount[c];
    if (r != c) ++rowCount[r];
  });
  for (int c = 0; c < n; ++c) ++lowerCount[c];  // room for a diagonal that A may not store
  lower.colStart.assign(n + 1, 0);
  rows.rowStart.assign(n + 1, 0);
  for (int k = 0; k < n; ++k) {
    lower.colStart[k + 1] = lower.colStart[k] + lowerCount[k];
    rows.rowStart[k + 1] = rows.rowStart[k] + rowCount[k];
  }
  lower.row.assign(lower.colStart[n], -1);
  rows.col.assign(rows.rowStart[n], -1);
  std::vector<int> lowerFill(lower.colStart.begin(), lower.colStart.end() - 1);
  std::vector<int> rowFill(rows.rowStart.begin(), rows.rowStart.end() - 1);
  for (int c = 0; c < n; ++c) lower.row[lowerFill[c]++] = c;
  visit([&](int r, int c) {
    if (r != c) {
      lower.row[lowerFill[c]++] = r;
      rows.col[rowFill[r]++] = c;
    }
  });
  // Sort each column and drop duplicates (the diagonal we added, or one stored on both triangles).
  std::vector<int> compact(n + 1, 0);
  int out = 0;
  for (int c = 0; c < n; ++c) {
    auto b = lower.row.begin() + lower.colStart[c], e = lower.row.begin() + lowerFill[c];
    std::sort(b, e);
    const int start = out;
    for (auto it = b; it != e; ++it)
      if (out == start || lower.row[out - 1] != *it) lower.row[out++] = *it;
    compact[c] = start;
  }
  compact[n] = out;
  lower.colStart = compact;
  lower.row.resize(out);
}

// Elimination tree of the permuted matrix (parent −1 at roots), Liu's algorithm with path compression.
std::vector<int> eliminationTree(int n, const RowPattern& rows) {
  std::vector<int> parent(n, -1), ancestor(n, -1);
  for (int k = 0; k < n; ++k)
    for (int p = rows.rowStart[k]; p < rows.rowStart[k + 1]; ++p) {
      int i = rows.col[p];
      while (i != -1 && i < k) {
        const int next = ancestor[i];
        ancestor[i] = k;
        if (next == -1) parent[i] = k;
        i = next;
      }
    }
  return parent;
}

// Postorder of a forest given by parent pointers: post[k] = the node visited k-th.
std::vector<int> postorder(const std::vector<int>& parent) {
  const int n = static_cast<int>(parent.size());
  std::vector<int> head(n, -1), next(n, -1), post;
  post.reserve(n);
  for (int j = n - 1; j >= 0; --j)
    if (parent[j] != -1) {
      next[j] = head[parent[j]];
      head[parent[j]] = j;
    }
  std::vector<int> stack;
  for (int root = 0; root < n; ++root) {
    if (parent[root] != -1) continue;
    stack.push_back(root);
    while (!stack.empty()) {
      const int v = stack.back();
      if (head[v] != -1) {
        const int child = head[v];
        head[v] = next[child];
        stack.push_back(child);
      } else {
        stack.pop_back();
        post.push_back(v);
      }
    }
  }
  return post;
}

// A itself when compressed, else a compressed copy held in `storage`.
template <typename Matrix>
const Matrix& compressedForm(const Matrix& A, Matrix& storage) {
  if (A.isCompressed()) return A;
  storage = A;
  storage.makeCompressed();
  return storage;
}

}  // namespace

#if defined(__linux__) && !defined(__EMSCRIPTEN__)
namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kLargeBlock = std::size_t(4) << 20;
}  // namespace
#endif

void* allocateLarge(std::size_t bytes) {
#if defined(__linux__) && !defined(__EMSCRIPTEN__)
  if (bytes >= kLargeBlock) {
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    madvise(p, rounded, MADV_HUGEPAGE);  // a hint: failure leaves ordinary pages
    return p;
  }
#endif
  return ::operator new(bytes);
}

void deallocateLarge(void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && !defined(__EMSCRIPTEN__)
  if (bytes >= kLargeBlock) {
    std::free(p);
    return;
  }
#endif
  ::operator delete(p);
}

template <typename Scalar>
Status SupernodalCholesky<Scalar>::analyze(const SparseMatrix& Ain, const std::vector<Vec3>* coordinates) {
  analyzed_ = factorized_ = false;
  try {
    if (Ain.rows() != Ain.cols()) return Status::internal("cholesky: the matrix is not square");
    SparseMatrix compressed;
    const SparseMatrix& A = compressedForm(Ain, compressed);
    const int n = static_cast<int>(A.rows());
    n_ = n;
    if (n == 0) {  // nothing to factor; solve() returns the empty vector
      iperm_.clear();
      superFirst_.assign(1, 0);
      superOf_.clear();
      rowStart_.assign(1, 0);
      rowIndex_.clear();
      panelStart_.assign(1, 0);
      scatter_.clear();
      entryStart_.assign(1, 0);
      entryOf_.clear();
      updaterStart_.assign(1, 0);
      updaters_.clear();
      superParent_.clear();
      superWork_.clear();
      previousValues_.clear();
      patternOuter_.assign(1, 0);
      patternInner_.clear();
      threadRanges_.assign(1, {{0, 0}});
      topSupernodes_.clear();
      factorEntries_ = 0;
      factorFlops_ = 0;
      analyzed_ = true;
      return Status::success();
    }

    // ---------------------------------------------------------------- fill-reducing ordering
    // Nested dissection or AMD on the symmetric pattern, then the elimination tree's postorder (same
    // fill, contiguous supernodes).
    std::vector<int> perm(n);
    {
      AdjacencyGraph graph;  // symmetric pattern without the diagonal
      graph.start.assign(n + 1, 0);
      for (int j = 0; j < n; ++j)
        for (typename SparseMatrix::InnerIterator it(A, j); it; ++it) {
          const int i = static_cast<int>(it.row());
          if (i <= j) continue;
          ++graph.start[i + 1];
          ++graph.start[j + 1];
        }
      for (int v = 0; v < n; ++v) graph.start[v + 1] += graph.start[v];
      graph.adjacency.resize(graph.start[n]);
      {
        std::vector<int> fill(graph.start.begin(), graph.start.end() - 1);
        for (int j = 0; j < n; ++j)
          for (typename SparseMatrix::InnerIterator it(A, j); it; ++it) {
            const int i = static_cast<int>(it.row());
            if (i <= j) continue;
            graph.adjacency[fill[i]++] = j;
            graph.adjacency[fill[j]++] = i;
          }
      }
      nestedDissection_ = options_.ordering == CholeskyOrdering::NestedDissection;
      if (nestedDissection_) {
        OrderingResult nd = nestedDissectionOrdering(graph, NestedDissectionOptions{}, coordinates);
        if (!nd.status.ok()) return nd.status;
        for (int k = 0; k < n; ++k) perm[nd.order[k]] = k;
      } else {
        // Eigen's AMD reads a full symmetric pattern with the diagonal.
        Eigen::SparseMatrix<double, Eigen::ColMajor, int> pattern(n, n);
        pattern.reserve(Eigen::VectorXi::Constant(n, 1) + Eigen::Map<const Eigen::VectorXi>(graph.start.data() + 1, n) -
                        Eigen::Map<const Eigen::VectorXi>(graph.start.data(), n));
        for (int j = 0; j < n; ++j) {
          pattern.insert(j, j) = 1.0;
          for (int p = graph.start[j]; p < graph.start[j + 1]; ++p) pattern.insert(graph.adjacency[p], j) = 1.0;
        }
        pattern.makeCompressed();
        Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> amd;
        Eigen::AMDOrdering<int>()(pattern, amd);  // amd.indices()[k] = original index of pivot k
        for (int k = 0; k < n; ++k) perm[amd.indices()[k]] = k;
      }
    }
    LowerPattern lower;
    RowPattern rowPattern;
    permutedPatterns(A, perm, lower, rowPattern);
    {
      const std::vector<int> post = postorder(eliminationTree(n, rowPattern));
      std::vector<int> rank(n);
      for (int k = 0; k < n; ++k) rank[post[k]] = k;
      for (int i = 0; i < n; ++i) perm[i] = rank[perm[i]];
      permutedPatterns(A, perm, lower, rowPattern);
    }
    iperm_.assign(n, 0);
    for (int i = 0; i < n; ++i) iperm_[perm[i]] = i;
    const std::vector<int> parent = eliminationTree(n, rowPattern);

    // ---------------------------------------------------------------- column counts (row subtrees)
    std::vector<long> colCount(n, 1);
    {
      std::vector<int> mark(n, -1);
      for (int k = 0; k < n; ++k) {
        mark[k] = k;
        for (int p = rowPattern.rowStart[k]; p < rowPattern.rowStart[k + 1]; ++p)
          for (int i = rowPattern.col[p]; mark[i] != k; i = parent[i]) {
            ++colCount[i];
            mark[i] = k;
          }
      }
    }
    factorEntries_ = 0;
    factorFlops_ = 0;
    for (int j = 0; j < n; ++j) {
      factorEntries_ += colCount[j];
      factorFlops_ += static_cast<double>(colCount[j]) * static_cast<double>(colCount[j]);
    }
    std::vector<int> children(n, 0);
    for (int j = 0; j < n; ++j)
      if (parent[j] != -1) ++children[parent[j]];

    // ---------------------------------------------------------------- supernodes
    // Fundamental: j joins j − 1 when j is j − 1's only parent-child link and the structures nest.
    std::vector<int> fundamentalFirst{0};
    for (int j = 1; j < n; ++j)
      if (!(parent[j - 1] == j && colCount[j - 1] == colCount[j] + 1 && children[j] == 1))
        fundamentalFirst.push_back(j);
    fundamentalFirst.push_back(n);
    // Relaxed amalgamation: merge a supernode into the next one (its parent, when it is the
    // parent's last child) if the merged panel is small or has few explicit zeros.
    struct Merged { int first, last; long trueEntries; long below; };
    std::vector<Merged> merged;
    for (std::size_t f = 0; f + 1 < fundamentalFirst.size(); ++f) {
      const int first = fundamentalFirst[f], last = fundamentalFirst[f + 1] - 1;
      long entries = 0;
      for (int j = first; j <= last; ++j) entries += colCount[j];
      Merged p{first, last, entries, colCount[last] - 1};
      if (!merged.empty()) {
        const Merged& s = merged.back();
        if (parent[s.last] == p.first) {
          const long cols = p.last - s.first + 1;
          const long dense = cols * (cols + 1) / 2 + cols * p.below;
          const double zeros = static_cast<double>(dense - s.trueEntries - p.trueEntries) / static_cast<double>(dense);
          const bool merge = (cols <= 16 && zeros < 0.3) || (cols <= 48 && zeros < 0.1) || zeros < 0.05;
          if (merge) {
            p.first = s.first;
            p.trueEntries += s.trueEntries;
            merged.pop_back();
          }
        }
      }
      merged.push_back(p);
    }
    const int S = static_cast<int>(merged.size());
    superFirst_.assign(S + 1, n);
    superOf_.assign(n, 0);
    for (int s = 0; s < S; ++s) {
      superFirst_[s] = merged[s].first;
      for (int j = merged[s].first; j <= merged[s].last; ++j) superOf_[j] = s;
    }

    // ---------------------------------------------------------------- row structure per supernode
    // rows(s) = its columns, then the rows below them of A's columns in s and of the children's rows.
    rowStart_.assign(S + 1, 0);
    rowIndex_.clear();
    {
      std::vector<int> childHead(S, -1), childNext(S, -1), mark(n, -1), below;
      for (int s = 0; s < S; ++s) {
        const int first = superFirst_[s], last = superFirst_[s + 1] - 1;
        below.clear();
        for (int c = first; c <= last; ++c)
          for (int p = lower.colStart[c]; p < lower.colStart[c + 1]; ++p) {
            const int r = lower.row[p];
            if (r > last && mark[r] != s) {
              mark[r] = s;
              below.push_back(r);
            }
          }
        for (int k = childHead[s]; k != -1; k = childNext[k])
          for (int p = rowStart_[k]; p < rowStart_[k + 1]; ++p) {
            const int r = rowIndex_[p];
            if (r > last && mark[r] != s) {
              mark[r] = s;
              below.push_back(r);
            }
          }
        std::sort(below.begin(), below.end());
        for (int c = first; c <= last; ++c) rowIndex_.push_back(c);
        rowIndex_.insert(rowIndex_.end(), below.begin(), below.end());
        rowStart_[s + 1] = static_cast<int>(rowIndex_.size());
        if (!below.empty()) {
          const int ps = superOf_[below.front()];
          childNext[s] = childHead[ps];
          childHead[ps] = s;
        }
      }
    }
    panelStart_.assign(S + 1, 0);
    for (int s = 0; s < S; ++s) {
      const long m = rowStart_[s + 1] - rowStart_[s], cols = superFirst_[s + 1] - superFirst_[s];
      panelStart_[s + 1] = panelStart_[s] + m * cols;
    }

    // ---------------------------------------------------------------- updaters per supernode
    // (k, p) in s's list: supernode k < s has rows in s's columns from its p-th row on (its rows are
    // sorted, so they are the ones up to s's last column); listed by increasing k, the order the
    // updates are applied in.
    updaterStart_.assign(S + 1, 0);
    auto forEachTarget = [&](int k, auto&& visit) {
      const int cols = superFirst_[k + 1] - superFirst_[k];
      for (int p = rowStart_[k] + cols; p < rowStart_[k + 1];) {
        const int t = superOf_[rowIndex_[p]];
        visit(t, p - rowStart_[k]);
        while (p < rowStart_[k + 1] && rowIndex_[p] < superFirst_[t + 1]) ++p;
      }
    };
    for (int k = 0; k < S; ++k) forEachTarget(k, [&](int t, int) { ++updaterStart_[t + 1]; });
    for (int t = 0; t < S; ++t) updaterStart_[t + 1] += updaterStart_[t];
    updaters_.resize(static_cast<std::size_t>(updaterStart_[S]));
    {
      std::vector<int> fill(updaterStart_.begin(), updaterStart_.end() - 1);
      for (int k = 0; k < S; ++k) forEachTarget(k, [&](int t, int p) { updaters_[fill[t]++] = {k, p}; });
    }

    // ---------------------------------------------------------------- thread schedule
    // Subtrees of the supernodal elimination tree are independent (a supernode is updated only by
    // its descendants). Starting from the roots, the heaviest subtree is split into its root (done
    // after the threads join) and its children, until the subtrees pack into `threads` bins of
    // nearly equal work (longest first) — keeping the split with the least estimated time,
    // max(bin) + top, the split supernodes of the top (kSplitMinWork) counting half. Work ≈ Σ over
    // columns of (rows below)², the multiply-adds of the updates.
    threadRanges_.assign(1, {{0, S}});
    topSupernodes_.clear();
    {
      int threads = std::max(1, options_.threads);
#if !MF_HAS_THREADS
      threads = 1;  // the single-threaded wasm build
#endif
      std::vector<int>& sParent = superParent_;
      sParent.assign(S, -1);
      std::vector<int> firstDescendant(S);
      std::vector<double>& work = superWork_;
      work.assign(S, 0.0);
      double total = 0;
      for (int s = 0; s < S; ++s) {
        const int m = rowStart_[s + 1] - rowStart_[s], cols = superFirst_[s + 1] - superFirst_[s];
        if (m > cols) sParent[s] = superOf_[rowIndex_[rowStart_[s] + cols]];
        for (int c = 0; c < cols; ++c) work[s] += static_cast<double>(m - c) * static_cast<double>(m - c);
        firstDescendant[s] = s;
        total += work[s];
      }
      std::vector<double> subtree(work);
      for (int s = 0; s < S; ++s)
        if (sParent[s] != -1) {
          subtree[sParent[s]] += subtree[s];
          firstDescendant[sParent[s]] = std::min(firstDescendant[sParent[s]], firstDescendant[s]);
        }
      if (threads > 1 && total >= kParallelMinWork) {
        std::vector<std::vector<int>> childrenOf(S);
        std::vector<int> frontier;
        for (int s = 0; s < S; ++s) (sParent[s] == -1 ? frontier : childrenOf[sParent[s]]).push_back(s);
        std::vector<int> top, bestFrontier, bestTop;
        double topWork = 0, best = total;
        auto byWork = [&](int x, int y) { return subtree[x] != subtree[y] ? subtree[x] > subtree[y] : x < y; };
        auto pack = [&](std::vector<std::vector<int>>* bins) {
          std::vector<int> f = frontier;
          std::sort(f.begin(), f.end(), byWork);
          std::vector<double> load(threads, 0.0);
          if (bins) bins->assign(threads, {});
          for (int r : f) {
            const int b = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
            load[b] += subtree[r];
            if (bins) (*bins)[b].push_back(r);
          }
          return *std::max_element(load.begin(), load.end());
        };
        for (int step = 0; step < 256 && !frontier.empty() && topWork < 0.5 * total; ++step) {
          const double estimate = pack(nullptr) + topWork;
          if (estimate < best) {
            best = estimate;
            bestFrontier = frontier;
            bestTop = top;
          }
          auto heaviest = std::min_element(frontier.begin(), frontier.end(), byWork);
          const int r = *heaviest;
          if (childrenOf[r].empty()) break;
          frontier.erase(heaviest);
          frontier.insert(frontier.end(), childrenOf[r].begin(), childrenOf[r].end());
          top.push_back(r);
          topWork += (work[r] >= kSplitMinWork ? 0.5 : 1.0) * work[r];  // split ones: halves on two threads
        }
        if (best < 0.9 * total) {  // worth a thread
          frontier = bestFrontier;
          std::vector<std::vector<int>> bins;
          pack(&bins);
          threadRanges_.assign(threads, {});
          for (int b = 0; b < threads; ++b) {
            std::sort(bins[b].begin(), bins[b].end());
            for (int r : bins[b]) threadRanges_[b].push_back({firstDescendant[r], r + 1});
          }
          topSupernodes_ = bestTop;
          std::sort(topSupernodes_.begin(), topSupernodes_.end());
        }
      }
    }

    // ---------------------------------------------------------------- where A's entries go
    scatter_.assign(static_cast<std::size_t>(A.nonZeros()), -1);
    entryStart_.assign(S + 1, 0);
    {
      std::vector<int> local(n, -1);
      // Entries are visited column by column of the permuted matrix's supernodes through a list per
      // permuted column (so each supernode's local row map is set once).
      std::vector<int> entryStart(n + 1, 0);
      std::vector<std::pair<int, long>> entries;  // per permuted column c: (permuted row, 2·k + conj)
      std::vector<int> count(n, 0);
      for (int j = 0; j < n; ++j)
        for (typename SparseMatrix::InnerIterator it(A, j); it; ++it)
          if (it.row() >= j) ++count[std::min(perm[it.row()], perm[j])];
      for (int c = 0; c < n; ++c) entryStart[c + 1] = entryStart[c] + count[c];
      entries.resize(entryStart[n]);
      std::vector<int> fill(entryStart.begin(), entryStart.end() - 1);
      const int* outer = A.outerIndexPtr();
      for (int j = 0; j < n; ++j)
        for (int k = outer[j]; k < outer[j + 1]; ++k) {
          const int i = A.innerIndexPtr()[k];
          if (i < j) continue;
          const int a = perm[i], b = perm[j];
          const int c = std::min(a, b), r = std::max(a, b);
          // C(r, c) = A(i, j) when a >= b, else conj(A(i, j)).
          entries[fill[c]++] = {r, 2L * k + (a < b ? 1 : 0)};
        }
      for (int s = 0; s < S; ++s) {
        const int m = rowStart_[s + 1] - rowStart_[s];
        for (int p = 0; p < m; ++p) local[rowIndex_[rowStart_[s] + p]] = p;
        for (int c = superFirst_[s]; c < superFirst_[s + 1]; ++c)
          for (int e = entryStart[c]; e < entryStart[c + 1]; ++e) {
            const int r = entries[e].first;
            const long k = entries[e].second >> 1, conj = entries[e].second & 1;
            const long position = panelStart_[s] + static_cast<long>(c - superFirst_[s]) * m + local[r];
            scatter_[k] = 2 * position + conj;
            entryStart_[s + 1] += 1;
          }
      }
    }
    // A's entries by the supernode whose panel they go to (a partial refactorisation re-scatters only
    // the refactorised supernodes' entries).
    for (int t = 0; t < S; ++t) entryStart_[t + 1] += entryStart_[t];
    entryOf_.resize(static_cast<std::size_t>(entryStart_[S]));
    {
      std::vector<long> fill(entryStart_.begin(), entryStart_.end() - 1);
      std::size_t t = 0;
      for (std::size_t k = 0; k < scatter_.size(); ++k) {
        if (scatter_[k] < 0) continue;
        const long position = scatter_[k] >> 1;
        // the supernode holding the position: panels are contiguous and in order
        if (position < panelStart_[t] || position >= panelStart_[t + 1])
          t = static_cast<std::size_t>(std::upper_bound(panelStart_.begin(), panelStart_.end(), position) - panelStart_.begin() - 1);
        entryOf_[fill[t]++] = static_cast<long>(k);
      }
    }
    previousValues_.clear();
    patternOuter_.assign(A.outerIndexPtr(), A.outerIndexPtr() + n + 1);
    patternInner_.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
    values_.clear();
    analyzed_ = true;
    return Status::success();
  } catch (const std::bad_alloc&) {
    return Status::invalid("cholesky: out of memory in the symbolic factorisation (" + std::to_string(Ain.rows()) +
                           " unknowns)");
  } catch (const std::exception& e) {
    return Status::internal(std::string("cholesky: ") + e.what());
  }
}

template <typename Scalar>
Status SupernodalCholesky<Scalar>::factorize(const SparseMatrix& Ain) {
  const bool hadFactor = factorized_;
  factorized_ = false;
  splitSupernodes_ = 0;
  if (!analyzed_) return Status::internal("cholesky: factorize() before analyzePattern()");
  try {
    SparseMatrix compressed;
    const SparseMatrix& A = compressedForm(Ain, compressed);
    if (A.rows() != n_ || A.cols() != n_ || A.nonZeros() != static_cast<long>(patternInner_.size()) ||
        !std::equal(patternOuter_.begin(), patternOuter_.end(), A.outerIndexPtr()) ||
        !std::equal(patternInner_.begin(), patternInner_.end(), A.innerIndexPtr()))
      return Status::internal("cholesky: factorize() got a pattern other than the analysed one");
    using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
    using Panel = Eigen::Map<Dense>;
    const int S = supernodes();
    const Scalar* a = A.valuePtr();
    // Which supernodes to compute: all, or — after a factorisation of the same pattern — only those
    // whose panel holds a changed entry of A and their ancestors (refactorized, 1 = compute). A
    // supernode's values depend only on its entries of A and its descendants' values, so the others
    // keep theirs and the factor is bitwise the one a whole factorisation gives. (When the changed
    // part carries most of the work, the whole factor is computed.)
    std::vector<char> refactorized;
    if (hadFactor && previousValues_.size() == static_cast<std::size_t>(A.nonZeros())) {
      refactorized.assign(S, 0);
      for (int t = 0; t < S; ++t) {
        bool changed = false;
        for (long e = entryStart_[t]; e < entryStart_[t + 1] && !changed; ++e) {
          const long k = entryOf_[e];
          changed = !(a[k] == previousValues_[k]);
        }
        if (!changed) continue;
        for (int u = t; u != -1 && !refactorized[u]; u = superParent_[u]) refactorized[u] = 1;
      }
      double work = 0, total = 0;
      for (int t = 0; t < S; ++t) {
        total += superWork_[t];
        if (refactorized[t]) work += superWork_[t];
      }
      if (work > kPartialMaxShare * total) refactorized.clear();
    }
    refactorizedSupernodes_ = 0;
    if (refactorized.empty()) {
      values_.assign(static_cast<std::size_t>(panelStart_[S]), Scalar(0));
      for (std::size_t k = 0; k < scatter_.size(); ++k) {
        if (scatter_[k] < 0) continue;
        const Scalar v = a[k];
        values_[scatter_[k] >> 1] += (scatter_[k] & 1) ? Eigen::numext::conj(v) : v;
      }
      refactorizedSupernodes_ = S;
    } else {
      for (int t = 0; t < S; ++t) {
        if (!refactorized[t]) continue;
        ++refactorizedSupernodes_;
        std::fill(values_.begin() + panelStart_[t], values_.begin() + panelStart_[t + 1], Scalar(0));
        for (long e = entryStart_[t]; e < entryStart_[t + 1]; ++e) {  // in increasing k, as above
          const long k = entryOf_[e];
          const Scalar v = a[k];
          values_[scatter_[k] >> 1] += (scatter_[k] & 1) ? Eigen::numext::conj(v) : v;
        }
      }
    }
    previousValues_.clear();  // valid again once this factorisation succeeds
    auto compute = [&](int t) { return refactorized.empty() || refactorized[t]; };
    // Left-looking: each supernode applies the updates of its updaters (updaters_: the earlier
    // supernodes with rows in its columns) in increasing order of the updater, so the sums run in the
    // same order whatever the number of threads.
    const dense::Isa isa = options_.wide_kernels ? dense::bestIsa() : dense::Isa::Baseline;
    const int workers = static_cast<int>(threadRanges_.size());
    struct Workspace {
      std::vector<int> local;
      std::vector<Scalar> W;  // one update block, grown to the largest block met
      std::vector<Scalar> secondW;  // the same for the second half of a split supernode's updates
      int badColumn = -1;     // first column whose pivot was not positive
      std::string error;      // an exception's message
    };
    // The updates of s's updaters (increasing K) into the columns [c0, c1) of supernode s: one dense
    // product W = −B Cᴴ per updater K over K's rows from the first one among those columns, scattered
    // into s's panel (local: s's row → panel row). Each entry of W is the same sum whatever [c0, c1)
    // is, and each panel entry gets its updaters' sums in the same order, so column slices may be
    // updated apart (on two threads) with the same result.
    auto applyUpdates = [&](int s, int c0, int c1, const std::vector<int>& local, std::vector<Scalar>& W) {
      const int first = superFirst_[s], m = rowStart_[s + 1] - rowStart_[s];
      Scalar* Ls = values_.data() + panelStart_[s];
      for (int u = updaterStart_[s]; u < updaterStart_[s + 1]; ++u) {
        const int k = updaters_[u].first;
        const int mk = rowStart_[k + 1] - rowStart_[k], ck = superFirst_[k + 1] - superFirst_[k];
        const int* rk = rowIndex_.data() + rowStart_[k];
        int a = updaters_[u].second;
        while (a < mk && rk[a] < first + c0) ++a;
        int b = a;
        while (b < mk && rk[b] < first + c1) ++b;
        if (a == b) continue;
        Panel Lk(values_.data() + panelStart_[k], mk, ck);
        const int mb = mk - a, nb = b - a;
        const std::size_t block = static_cast<std::size_t>(mb) * static_cast<std::size_t>(nb);
        if (W.size() < block) W.resize(block);
        Panel Wk(W.data(), mb, nb);
        if (ck <= kSmallInner) {  // small inner size: no packing overhead
          Wk.noalias() = -Lk.middleRows(a, mb).lazyProduct(Lk.middleRows(a, nb).adjoint());
        } else {  // W = −B Cᴴ, lower part (rows ii ≥ jj) only
          std::fill(W.begin(), W.begin() + static_cast<long>(block), Scalar(0));
          dense::gemmSubNH(isa, mb, nb, ck, Lk.data() + a, mk, Lk.data() + a, mk, Wk.data(), mb, true);
        }
        for (int jj = 0; jj < nb; ++jj) {
          Scalar* target = Ls + static_cast<long>(rk[a + jj] - first) * m;
          const Scalar* w = Wk.data() + static_cast<long>(jj) * mb;
          for (int ii = jj; ii < mb; ++ii) target[local[rk[a + ii]]] += w[ii];
        }
      }
    };
    // Above the subtrees, with a second thread (helper), a split supernode (kSplitMinWork) is done in
    // halves on the helper and this thread: its updates by column slices, its panel's larger products
    // by columns (dense::panelCholeskyInHalves). Both give the values of the serial code, so the factor
    // is the same on any number of threads.
    HalfWorker* helper = nullptr;
    std::string helperError;
    const dense::InHalves inHalves = [&](const std::function<void()>& firstHalf,
                                         const std::function<void()>& secondHalf) {
      helper->run([&] {
        try {
          secondHalf();
        } catch (const std::exception& e) {
          helperError = e.what()[0] ? e.what() : "exception";
        } catch (...) {
          helperError = "exception";
        }
      });
      try {
        firstHalf();
      } catch (...) {
        helper->wait();
        throw;
      }
      helper->wait();
      if (!helperError.empty()) throw std::runtime_error(helperError);
    };
    auto factorSupernode = [&](int s, Workspace& ws) -> bool {
      const int first = superFirst_[s], last = superFirst_[s + 1] - 1, cols = last - first + 1;
      const int m = rowStart_[s + 1] - rowStart_[s];
      const int* rows = rowIndex_.data() + rowStart_[s];
      for (int p = 0; p < m; ++p) ws.local[rows[p]] = p;
      Scalar* L = values_.data() + panelStart_[s];
      const bool split = helper && superWork_[s] >= kSplitMinWork;
      if (split) ++splitSupernodes_;  // (only above the subtrees, on this thread)
      if (!split) {
        applyUpdates(s, 0, cols, ws.local, ws.W);
      } else {
        // Column c receives about (m − c) rows of each update.
        const int cut = std::max(1, dense::halvingColumn(m, cols));
        inHalves([&] { applyUpdates(s, 0, cut, ws.local, ws.W); },
                 [&] { applyUpdates(s, cut, cols, ws.local, ws.secondW); });
      }
      // L_D L_Dᴴ = D and X := X L_D⁻ᴴ for the rows below, in one panel factorisation (split: its
      // larger products in column halves).
      const int bad = split ? dense::panelCholeskyInHalves(isa, m, cols, L, m, inHalves)
                            : dense::panelCholesky(isa, m, cols, L, m);
      if (bad >= 0) {
        ws.badColumn = first + bad;
        return false;
      }
      return true;
    };
    // Independent subtrees (threadRanges_[w]: ranges of supernodes, children before parents) on
    // `workers` threads, then the supernodes above them (topSupernodes_) on this one, with a helper
    // thread for the split ones.
    std::vector<Workspace> ws(std::max(1, workers));
    auto runRanges = [&](int w) {
      try {
        ws[w].local.assign(n_, -1);
        for (const auto& range : threadRanges_[w])
          for (int s = range.first; s < range.second; ++s)
            if (compute(s) && !factorSupernode(s, ws[w])) return;
      } catch (const std::exception& e) {
        ws[w].error = e.what();
        if (ws[w].error.empty()) ws[w].error = "exception";
      }
    };
#if MF_HAS_THREADS
    if (workers > 1) {
      std::vector<std::thread> pool;
      for (int w = 1; w < workers; ++w) pool.emplace_back(runRanges, w);
      runRanges(0);
      for (std::thread& t : pool) t.join();
    } else
#endif
      for (int w = 0; w < workers; ++w) runRanges(w);
    auto failure = [&]() -> Status {
      for (const Workspace& w : ws) {
        if (!w.error.empty()) return Status::internal("cholesky: " + w.error);
        if (w.badColumn >= 0)
          return Status::invalid("cholesky: the matrix is not positive definite (pivot " +
                                 std::to_string(iperm_[w.badColumn]) + ")");
      }
      return Status::success();
    };
    if (Status f = failure(); !f.ok()) return f;
    if (ws[0].local.empty()) ws[0].local.assign(n_, -1);
#if MF_HAS_THREADS
    std::optional<HalfWorker> topHelper;  // only when a top supernode is split
    if (workers > 1 && std::any_of(topSupernodes_.begin(), topSupernodes_.end(),
                                   [&](int t) { return compute(t) && superWork_[t] >= kSplitMinWork; }))
      helper = &topHelper.emplace();
#endif
    for (const int s : topSupernodes_)
      if (compute(s) && !factorSupernode(s, ws[0])) return failure();
    previousValues_.assign(a, a + A.nonZeros());
    factorized_ = true;
    return Status::success();
  } catch (const std::bad_alloc&) {
    return Status::invalid("cholesky: out of memory for the factor (" + std::to_string(panelStart_.back()) +
                           " entries)");
  } catch (const std::exception& e) {
    return Status::internal(std::string("cholesky: ") + e.what());
  }
}

template <typename Scalar>
typename SupernodalCholesky<Scalar>::Vector SupernodalCholesky<Scalar>::solve(const Vector& b) const {
  if (!factorized_ || b.size() != n_) return Vector::Constant(n_, Scalar(std::numeric_limits<double>::quiet_NaN()));
  const dense::Isa isa = options_.wide_kernels ? dense::bestIsa() : dense::Isa::Baseline;
  // The permuted vector and one panel's rows, kept per thread between calls: an eigen solve makes
  // dozens of solves, and fresh pages cost a fault each (a tenth of a solve on a large mesh).
  thread_local std::vector<Scalar> x, v;
  if (x.size() < static_cast<std::size_t>(n_)) x.resize(n_);
  for (int k = 0; k < n_; ++k) x[k] = b[iperm_[k]];
  const int S = supernodes();
  const int maxRows = maxSupernodeRows();
  if (v.size() < static_cast<std::size_t>(maxRows)) v.resize(maxRows);
  for (int s = 0; s < S; ++s) {  // L y = P b
    const int first = superFirst_[s], cols = superFirst_[s + 1] - first, m = rowStart_[s + 1] - rowStart_[s];
    const int* rows = rowIndex_.data() + rowStart_[s];
    // A supernode whose right-hand side is still zero adds nothing (a sparse b, e.g. a unit vector,
    // is nonzero only along its elimination-tree paths to the root): skipped, bitwise the same.
    if (std::all_of(x.data() + first, x.data() + first + cols, [](const Scalar& a) { return a == Scalar(0); })) continue;
    std::copy(x.data() + first, x.data() + first + cols, v.begin());
    std::fill(v.begin() + cols, v.begin() + m, Scalar(0));
    dense::forwardSolve(isa, m, cols, values_.data() + panelStart_[s], m, v.data());
    std::copy(v.begin(), v.begin() + cols, x.data() + first);
    for (int i = cols; i < m; ++i) x[rows[i]] += v[i];
  }
  for (int s = S - 1; s >= 0; --s) {  // Lᴴ (P x) = y
    const int first = superFirst_[s], cols = superFirst_[s + 1] - first, m = rowStart_[s + 1] - rowStart_[s];
    const int* rows = rowIndex_.data() + rowStart_[s];
    for (int i = 0; i < m; ++i) v[i] = x[rows[i]];  // the supernode's own columns come first
    dense::backwardSolve(isa, m, cols, values_.data() + panelStart_[s], m, v.data());
    std::copy(v.begin(), v.begin() + cols, x.data() + first);
  }
  Vector out(n_);
  for (int k = 0; k < n_; ++k) out[iperm_[k]] = x[k];
  return out;
}

template <typename Scalar>
void SupernodalCholesky<Scalar>::forwardInPlace(RowMatrix& X) const {
  using PanelMap = Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>;
  const int r = static_cast<int>(X.cols());
  const int S = supernodes();
  const int maxRows = maxSupernodeRows();
  RowMatrix V(maxRows, r);
  for (int s = 0; s < S; ++s) {  // L Y = P B
    const int first = superFirst_[s], cols = superFirst_[s + 1] - first, m = rowStart_[s + 1] - rowStart_[s];
    const int* rows = rowIndex_.data() + rowStart_[s];
    const PanelMap P(values_.data() + panelStart_[s], m, cols);
    auto Xs = X.middleRows(first, cols);
    // Still zero (right-hand sides nonzero only on their elimination-tree paths, as unit vectors
    // are): nothing to solve or propagate; skipped, bitwise the same.
    if (std::all_of(X.data() + static_cast<std::ptrdiff_t>(first) * r, X.data() + static_cast<std::ptrdiff_t>(first + cols) * r,
                    [](const Scalar& a) { return a == Scalar(0); }))
      continue;
    P.topRows(cols).template triangularView<Eigen::Lower>().solveInPlace(Xs);
    if (m > cols) {
      V.topRows(m - cols).noalias() = P.bottomRows(m - cols) * Xs;
      for (int i = cols; i < m; ++i) X.row(rows[i]) -= V.row(i - cols);
    }
  }
}

template <typename Scalar>
void SupernodalCholesky<Scalar>::backwardInPlace(RowMatrix& X) const {
  using PanelMap = Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>;
  const int r = static_cast<int>(X.cols());
  const int S = supernodes();
  const int maxRows = maxSupernodeRows();
  RowMatrix V(maxRows, r);
  for (int s = S - 1; s >= 0; --s) {  // Lᴴ (P X) = Y
    const int first = superFirst_[s], cols = superFirst_[s + 1] - first, m = rowStart_[s + 1] - rowStart_[s];
    const int* rows = rowIndex_.data() + rowStart_[s];
    const PanelMap P(values_.data() + panelStart_[s], m, cols);
    auto Xs = X.middleRows(first, cols);
    if (m > cols) {
      for (int i = cols; i < m; ++i) V.row(i - cols) = X.row(rows[i]);
      Xs.noalias() -= P.bottomRows(m - cols).adjoint() * V.topRows(m - cols);
    }
    P.topRows(cols).template triangularView<Eigen::Lower>().adjoint().solveInPlace(Xs);
  }
}

template <typename Scalar>
typename SupernodalCholesky<Scalar>::DenseMatrix SupernodalCholesky<Scalar>::solveMany(const DenseMatrix& B) const {
  const int r = static_cast<int>(B.cols());
  if (!factorized_ || B.rows() != n_) return DenseMatrix::Constant(n_, r, Scalar(std::numeric_limits<double>::quiet_NaN()));
  RowMatrix X(n_, r);  // rows: the permuted unknowns (row-wise gathers and scatters are contiguous)
  for (int k = 0; k < n_; ++k) X.row(k) = B.row(iperm_[k]);
  forwardInPlace(X);
  backwardInPlace(X);
  DenseMatrix out(n_, r);
  for (int k = 0; k < n_; ++k) out.row(iperm_[k]) = X.row(k);
  return out;
}

template <typename Scalar>
typename SupernodalCholesky<Scalar>::DenseMatrix SupernodalCholesky<Scalar>::forwardMany(const DenseMatrix& B) const {
  const int r = static_cast<int>(B.cols());
  if (!factorized_ || B.rows() != n_) return DenseMatrix::Constant(n_, r, Scalar(std::numeric_limits<double>::quiet_NaN()));
  RowMatrix X(n_, r);
  for (int k = 0; k < n_; ++k) X.row(k) = B.row(iperm_[k]);
  forwardInPlace(X);
  return DenseMatrix(X);
}

template <typename Scalar>
typename SupernodalCholesky<Scalar>::DenseMatrix SupernodalCholesky<Scalar>::backwardMany(const DenseMatrix& Y) const {
  const int r = static_cast<int>(Y.cols());
  if (!factorized_ || Y.rows() != n_) return DenseMatrix::Constant(n_, r, Scalar(std::numeric_limits<double>::quiet_NaN()));
  RowMatrix X = Y;
  backwardInPlace(X);
  DenseMatrix out(n_, r);
  for (int k = 0; k < n_; ++k) out.row(iperm_[k]) = X.row(k);
  return out;
}

template class SupernodalCholesky<double>;
template class SupernodalCholesky<std::complex<double>>;

}  // namespace mf
