// nestedDissectionOrdering: a fill-reducing elimination order for the sparse Cholesky factorisation
// (SupernodalCholesky) of large matrices whose graph has small separators — surface meshes, whose
// face or vertex graphs are planar-like with separators of O(√n) vertices.
//
// Method: A. George, "Nested dissection of a regular finite element mesh", SIAM J. Numer. Anal. 10
// (1973), with the level-structure separators of George and Liu ("Computer Solution of Large Sparse
// Positive Definite Systems", Prentice-Hall 1981, Ch. 8):
//   * a part with more than leaf_size vertices is split by a vertex separator S: breadth-first levels
//     from a pseudo-peripheral vertex (Gibbs–Poole–Stockmeyer: repeat the search from a vertex of the
//     last level while the eccentricity grows); the middle level (the one where the level sizes reach
//     half the part) is the separator, thinned to its vertices that touch the next level;
//   * the parts on both sides are ordered recursively, first one side, then the other, then S — so S
//     is eliminated last and the two sides are independent subtrees of the elimination tree;
//   * parts of at most leaf_size vertices (and parts with no useful level separator) are ordered by
//     approximate minimum degree (Eigen's AMDOrdering);
//   * disconnected parts are ordered one component after another.
// On a surface mesh this makes large dense separator blocks at the top of the elimination tree (where
// dense kernels are fast) and less fill than minimum degree alone on large meshes.
#pragma once
#include <vector>

#include "core/common/status.h"
#include "core/common/types.h"

namespace mf {

struct NestedDissectionOptions {
  int leaf_size = 200;  // parts of at most this many vertices are ordered by minimum degree, not split
};

// Undirected graph in compressed rows: the neighbours of v are adjacency[start[v] .. start[v + 1]).
// Must be symmetric, without self-loops (a self-loop or duplicate is ignored).
struct AdjacencyGraph {
  std::vector<int> start{0};
  std::vector<int> adjacency;
  int vertices() const { return static_cast<int>(start.size()) - 1; }
};

struct OrderingResult {
  Status status;
  std::vector<int> order;   // order[k] = the vertex eliminated k-th (a permutation of 0..n-1)
  int separators = 0;       // level separators used (parts split)
  int largestSeparator = 0; // vertices in the largest of them (the top dense block, usually)
};

// coordinates (optional, one point per vertex, e.g. face centroids of a mesh's face graph): split by
// coordinate bisection instead of level structures — a plane through the median along the part's
// principal axis (M. T. Heath and P. Raghavan, "A Cartesian parallel nested dissection algorithm",
// SIAM J. Matrix Anal. Appl. 16, 1995), which keeps the parts compact and the separators short.
OrderingResult nestedDissectionOrdering(const AdjacencyGraph& graph, const NestedDissectionOptions& options = {},
                                        const std::vector<Vec3>* coordinates = nullptr);

}  // namespace mf
