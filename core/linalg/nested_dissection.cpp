#include "core/linalg/nested_dissection.h"

#include <Eigen/Eigenvalues>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <exception>
#include <new>
#include <string>

namespace mf {

namespace {

// Deeper than this the parts are ordered by minimum degree (a guard: balanced splits give log₂ n).
constexpr int kMaxDepth = 64;

class Dissection {
 public:
  Dissection(const AdjacencyGraph& g, const NestedDissectionOptions& o, const std::vector<Vec3>* x, OrderingResult& r)
      : g_(g), options_(o), coordinates_(x), result_(r), n_(g.vertices()), part_(n_, -1), stamp_(n_, -1), level_(n_, 0), local_(n_, -1) {}

  void run() {
    std::vector<int> all(n_);
    for (int v = 0; v < n_; ++v) all[v] = v;
    order(std::move(all), 0);
  }

 private:
  // Breadth-first search from root over the vertices of part id; returns them in visiting order
  // with level_ set; `levels` receives the number of levels.
  std::vector<int> bfs(int root, int id, int& levels) {
    std::vector<int> queue{root};
    ++search_;
    stamp_[root] = search_;
    level_[root] = 0;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int v = queue[head];
      for (int p = g_.start[v]; p < g_.start[v + 1]; ++p) {
        const int u = g_.adjacency[p];
        if (part_[u] != id || stamp_[u] == search_) continue;
        stamp_[u] = search_;
        level_[u] = level_[v] + 1;
        queue.push_back(u);
      }
    }
    levels = level_[queue.back()] + 1;
    return queue;
  }

  int degreeIn(int v, int id) const {
    int d = 0;
    for (int p = g_.start[v]; p < g_.start[v + 1]; ++p) d += part_[g_.adjacency[p]] == id;
    return d;
  }

  void minimumDegree(const std::vector<int>& V, int id) {
    const int m = static_cast<int>(V.size());
    if (m <= 3) {
      result_.order.insert(result_.order.end(), V.begin(), V.end());
      return;
    }
    for (int i = 0; i < m; ++i) local_[V[i]] = i;
    std::vector<Eigen::Triplet<double, int>> trip;
    trip.reserve(static_cast<std::size_t>(m) * 8);
    for (int i = 0; i < m; ++i) {
      trip.emplace_back(i, i, 1.0);
      const int v = V[i];
      for (int p = g_.start[v]; p < g_.start[v + 1]; ++p) {
        const int u = g_.adjacency[p];
        if (part_[u] == id && u != v) trip.emplace_back(local_[u], i, 1.0);
      }
    }
    Eigen::SparseMatrix<double, Eigen::ColMajor, int> pattern(m, m);
    pattern.setFromTriplets(trip.begin(), trip.end());
    Eigen::SparseMatrix<double, Eigen::ColMajor, int> symmetric = pattern;
    symmetric += Eigen::SparseMatrix<double, Eigen::ColMajor, int>(pattern.transpose());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> amd;
    Eigen::AMDOrdering<int>()(symmetric, amd);  // amd.indices()[k] = local index of pivot k
    for (int k = 0; k < m; ++k) result_.order.push_back(V[amd.indices()[k]]);
  }

  // Appends an elimination order of V (all of part_ id... set by the caller) to result_.order.
  void order(std::vector<int> V, int depth) {
    const int id = nextId_++;
    for (int v : V) part_[v] = id;
    const int m = static_cast<int>(V.size());
    if (m <= options_.leaf_size || depth >= kMaxDepth) {
      minimumDegree(V, id);
      return;
    }
    // Connected components: each is ordered on its own.
    int levels = 0;
    std::vector<int> reached = bfs(V.front(), id, levels);
    if (static_cast<int>(reached.size()) < m) {
      const int searched = search_;
      std::vector<int> rest;
      for (int v : V)
        if (stamp_[v] != searched) rest.push_back(v);
      order(std::move(reached), depth + 1);
      order(std::move(rest), depth + 1);
      return;
    }
    std::vector<int> left, right, separator;
    if (coordinates_) {
      geometricSplit(reached, left, right, separator);
    } else {
      levelSplit(reached, levels, id, left, right, separator);
    }
    if (left.empty() || right.empty()) {  // no separator splits this part (e.g. a clique)
      minimumDegree(V, id);
      return;
    }
    ++result_.separators;
    result_.largestSeparator = std::max(result_.largestSeparator, static_cast<int>(separator.size()));
    for (int v : separator) part_[v] = -2;  // no longer in either side
    V.clear();
    V.shrink_to_fit();
    order(std::move(left), depth + 1);
    order(std::move(right), depth + 1);
    result_.order.insert(result_.order.end(), separator.begin(), separator.end());
  }

  // Coordinate bisection: the part is cut at the median of its coordinates along their principal
  // axis; the separator is the cut's boundary vertices on the side where there are fewer of them.
  void geometricSplit(const std::vector<int>& V, std::vector<int>& left, std::vector<int>& right,
                      std::vector<int>& separator) {
    const std::vector<Vec3>& x = *coordinates_;
    Vec3 mean = Vec3::Zero();
    for (int v : V) mean += x[v];
    mean /= static_cast<double>(V.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int v : V) {
      const Vec3 d = x[v] - mean;
      C += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    const Vec3 axis = eig.eigenvectors().col(2);
    std::vector<std::pair<double, int>> key(V.size());
    for (std::size_t i = 0; i < V.size(); ++i) key[i] = {axis.dot(x[V[i]] - mean), V[i]};
    const std::size_t half = V.size() / 2;
    std::nth_element(key.begin(), key.begin() + half, key.end());
    const int id = part_[V.front()], sideId = nextId_++;
    for (std::size_t i = half; i < key.size(); ++i) part_[key[i].second] = sideId;  // the right side, for now
    std::vector<int> touchLeft, touchRight;
    for (int v : V) {
      const bool isRight = part_[v] == sideId;
      const int other = isRight ? id : sideId;
      bool touches = false;
      for (int p = g_.start[v]; p < g_.start[v + 1] && !touches; ++p) touches = part_[g_.adjacency[p]] == other;
      if (touches) (isRight ? touchRight : touchLeft).push_back(v);
    }
    const bool cutRight = touchRight.size() < touchLeft.size();
    separator = cutRight ? touchRight : touchLeft;
    for (int v : separator) part_[v] = -3;
    for (int v : V) {
      if (part_[v] == -3) continue;
      (part_[v] == sideId ? right : left).push_back(v);
    }
    for (int v : V) part_[v] = id;
  }

  // Level structure: breadth-first levels from a pseudo-peripheral vertex; the separator is the
  // level where the cumulative level sizes reach half the part, thinned to its vertices that touch
  // the next level.
  void levelSplit(std::vector<int> reached, int levels, int id, std::vector<int>& left, std::vector<int>& right,
                  std::vector<int>& separator) {
    const int m = static_cast<int>(reached.size());
    // Pseudo-peripheral root: restart from a vertex of minimum degree in the last level while the
    // number of levels grows.
    for (int sweep = 0; sweep < 4; ++sweep) {
      int best = -1, bestDegree = 0;
      for (auto it = reached.rbegin(); it != reached.rend() && level_[*it] == levels - 1; ++it) {
        const int d = degreeIn(*it, id);
        if (best == -1 || d < bestDegree) best = *it, bestDegree = d;
      }
      int newLevels = 0;
      std::vector<int> again = bfs(best, id, newLevels);
      const bool longer = newLevels > levels;
      reached = std::move(again);
      levels = newLevels;
      if (!longer) break;
    }
    // Middle level: where the cumulative level sizes reach half the part.
    std::vector<int> count(levels, 0);
    for (int v : reached) ++count[level_[v]];
    int L = 0;
    for (int seen = 0; L < levels; ++L) {
      seen += count[L];
      if (2 * seen >= m) break;
    }
    if (L + 1 < levels)
      for (int v : reached) {
        const int l = level_[v];
        if (l < L) left.push_back(v);
        else if (l > L) right.push_back(v);
        else {
          bool touchesNext = false;
          for (int p = g_.start[v]; p < g_.start[v + 1] && !touchesNext; ++p) {
            const int u = g_.adjacency[p];
            touchesNext = part_[u] == id && level_[u] == L + 1;
          }
          (touchesNext ? separator : left).push_back(v);
        }
      }
  }

  const AdjacencyGraph& g_;
  const NestedDissectionOptions& options_;
  const std::vector<Vec3>* coordinates_ = nullptr;
  OrderingResult& result_;
  int n_;
  std::vector<int> part_, stamp_, level_, local_;
  int nextId_ = 0, search_ = 0;
};

}  // namespace

OrderingResult nestedDissectionOrdering(const AdjacencyGraph& graph, const NestedDissectionOptions& options,
                                        const std::vector<Vec3>* coordinates) {
  OrderingResult r;
  try {
    const int n = graph.vertices();
    if (n < 0 || graph.start.empty() || graph.start.front() != 0 ||
        graph.start.back() != static_cast<int>(graph.adjacency.size())) {
      r.status = Status::internal("nested dissection: malformed adjacency graph");
      return r;
    }
    for (int v = 0; v < n; ++v)
      if (graph.start[v + 1] < graph.start[v]) {
        r.status = Status::internal("nested dissection: adjacency offsets decrease at vertex " + std::to_string(v));
        return r;
      }
    for (int u : graph.adjacency)
      if (u < 0 || u >= n) {
        r.status = Status::internal("nested dissection: neighbour " + std::to_string(u) + " is not a vertex");
        return r;
      }
    if (coordinates && static_cast<int>(coordinates->size()) != n) {
      r.status = Status::internal("nested dissection: " + std::to_string(coordinates->size()) + " coordinates for " +
                                  std::to_string(n) + " vertices");
      return r;
    }
    if (coordinates)
      for (int v = 0; v < n; ++v)
        if (!(*coordinates)[v].allFinite()) {
          r.status = Status::invalid("nested dissection: coordinate of vertex " + std::to_string(v) + " is not finite");
          return r;
        }
    if (options.leaf_size < 1) {
      r.status = Status::invalid("nested dissection: leaf_size must be >= 1");
      return r;
    }
    r.order.reserve(n);
    Dissection(graph, options, coordinates, r).run();
    if (static_cast<int>(r.order.size()) != n) {
      r.status = Status::internal("nested dissection: the order has " + std::to_string(r.order.size()) +
                                  " vertices, the graph " + std::to_string(n));
      r.order.clear();
    }
  } catch (const std::bad_alloc&) {
    r.status = Status::invalid("nested dissection: out of memory (" + std::to_string(graph.vertices()) + " vertices)");
    r.order.clear();
  } catch (const std::exception& e) {
    r.status = Status::internal(std::string("nested dissection: ") + e.what());
    r.order.clear();
  }
  return r;
}

}  // namespace mf
