#include "core/quads/cut_graph.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <queue>
#include <tuple>

#include "core/quads/seamless_map.h"

namespace mf {

namespace {

int mod4(int r) { return ((r % 4) + 4) % 4; }

}  // namespace

int bestMatching(const Mat2& F0, const Mat2& F1, const Mat2& Rbar) {
  Mat2 M = F1.inverse() * Rbar * F0;
  int best = 0;
  double bestErr = 1e300;
  for (int r = 0; r < 4; ++r) {
    double err = (M * quarterTurnMatrix(-r) - Mat2::Identity()).squaredNorm();
    if (err < bestErr) bestErr = err, best = r;
  }
  return best;
}

VertexData<int> singularityIndices(const Mesh& mesh, const EdgeData<int>& rotation) {
  VertexData<int> singularity(mesh.n_vertices(), 0);
  for (auto vh : mesh.vertices()) {
    if (mesh.is_boundary(vh)) continue;
    int sum = 0;
    for (auto oh : mesh.voh_range(vh)) {
      // Going CCW around v we cross the edge of prev(oh) from face(oh) to the next face.
      auto crossed = mesh.prev_halfedge_handle(oh);
      int e = mesh.edge_handle(crossed).idx();
      int from = mesh.face_handle(oh).idx();
      int f0 = mesh.face_handle(mesh.halfedge_handle(Mesh::EdgeHandle(e), 0)).idx();
      sum += (from == f0) ? rotation[e] : -rotation[e];
    }
    int s = mod4(sum);
    singularity[vh.idx()] = s == 3 ? -1 : s;  // 1 ↔ +1/4 turn, 3 ↔ −1/4, 2 ↔ ±1/2
  }
  return singularity;
}

namespace {

// Vertices on a boundary or feature curve.
std::vector<char> curveVertices(const Mesh& mesh, const Geometry& geometry) {
  std::vector<char> onCurve(mesh.n_vertices(), 0);
  for (auto eh : mesh.edges())
    if (geometry.boundary[eh.idx()] || geometry.feature[eh.idx()] || mesh.is_boundary(eh)) {
      auto h = mesh.halfedge_handle(eh, 0);
      onCurve[mesh.from_vertex_handle(h).idx()] = onCurve[mesh.to_vertex_handle(h).idx()] = 1;
    }
  return onCurve;
}

// Moves the index s of from_vertex(path[0]) along the halfedge path (see cancelSingularityPairs):
// crossing edge e from p to q changes the sum at p by δ·σ_p(e), σ_p = +1 when face(q→p) is f0;
// δ = −s·σ_p removes s at p and adds it at q.
void moveIndexAlong(const Mesh& mesh, CutGraph& cg, const std::vector<int>& path, int s) {
  for (int hi : path) {
    Mesh::HalfedgeHandle h(hi);
    int e = mesh.edge_handle(h).idx();
    int f0 = mesh.face_handle(mesh.halfedge_handle(Mesh::EdgeHandle(e), 0)).idx();
    int sigma = mesh.face_handle(mesh.opposite_halfedge_handle(h)).idx() == f0 ? 1 : -1;
    cg.rotation[e] = mod4(cg.rotation[e] - s * sigma);
    cg.cut[e] = true;
  }
}

}  // namespace

CutGraphResult cancelSingularityPairs(const Mesh& mesh, const Geometry& geometry, const CutGraph& cut,
                                      const EdgeData<double>& edgeLength, double maxLength) {
  CutGraphResult result;
  result.cut = cut;
  const int nV = static_cast<int>(mesh.n_vertices()), nE = static_cast<int>(mesh.n_edges());
  if (!(maxLength > 0) || static_cast<int>(edgeLength.size()) != nE) return result;
  CutGraph& cg = result.cut;
  // Vertices a path may not use: on a boundary or feature curve.
  const std::vector<char> onCurve = curveVertices(mesh, geometry);
  struct Pair {
    double length;
    int a, b;
    std::vector<int> halfedges;  // the path a → b
  };
  std::vector<Pair> pairs;
  std::vector<double> dist(nV, std::numeric_limits<double>::infinity());
  std::vector<int> via(nV, -1);  // halfedge reaching the vertex
  for (int a = 0; a < nV; ++a) {
    if (cg.singularity[a] != 1 || onCurve[a]) continue;
    // Dijkstra from a, out to maxLength, through regular vertices off the curves.
    std::vector<int> touched{a};
    using QE = std::pair<double, int>;
    std::priority_queue<QE, std::vector<QE>, std::greater<QE>> queue;
    dist[a] = 0;
    queue.push({0, a});
    while (!queue.empty()) {
      auto [d, v] = queue.top();
      queue.pop();
      if (d > dist[v]) continue;
      if (v != a && cg.singularity[v] != 0) {
        if (cg.singularity[v] == -1) {
          Pair p{d, a, v, {}};
          for (int w = v; w != a;) {
            int h = via[w];
            p.halfedges.push_back(h);
            w = mesh.from_vertex_handle(Mesh::HalfedgeHandle(h)).idx();
          }
          std::reverse(p.halfedges.begin(), p.halfedges.end());
          pairs.push_back(std::move(p));
        }
        continue;  // not through another singularity
      }
      for (auto oh : mesh.voh_range(Mesh::VertexHandle(v))) {
        int w = mesh.to_vertex_handle(oh).idx();
        if (onCurve[w]) continue;
        double nd = d + edgeLength[mesh.edge_handle(oh).idx()];
        if (!(nd < maxLength) || !(nd < dist[w])) continue;
        if (!std::isfinite(dist[w])) touched.push_back(w);
        dist[w] = nd;
        via[w] = oh.idx();
        queue.push({nd, w});
      }
    }
    for (int v : touched) dist[v] = std::numeric_limits<double>::infinity(), via[v] = -1;
  }
  // Ties by the vertices: std::sort orders equal keys differently in libstdc++ and libc++ (native, wasm).
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return std::tie(x.length, x.a, x.b) < std::tie(y.length, y.a, y.b); });
  std::vector<char> used(nV, 0);
  for (const Pair& p : pairs) {
    if (used[p.a] || used[p.b]) continue;
    used[p.a] = used[p.b] = 1;
    moveIndexAlong(mesh, cg, p.halfedges, 1);  // a's +1 travels to b and cancels its −1
    ++result.cancelledPairs;
  }
  if (result.cancelledPairs == 0) return result;
  VertexData<int> singularity = singularityIndices(mesh, cg.rotation);
  for (int v = 0; v < nV; ++v) {
    int expected = used[v] ? 0 : cg.singularity[v];
    if (singularity[v] != expected) {
      result.status = Status::internal("singularity pair cancellation changed the index of vertex " + std::to_string(v));
      return result;
    }
  }
  cg.singularity = std::move(singularity);
  return result;
}

CutGraphResult computeCutGraph(const Mesh& mesh, const Geometry& geometry, const FrameField& field) {
  CutGraphResult result;
  const int nF = static_cast<int>(mesh.n_faces()), nE = static_cast<int>(mesh.n_edges()),
            nV = static_cast<int>(mesh.n_vertices());
  if (static_cast<int>(field.frame.size()) != nF || field.symmetry != 4) {
    result.status = Status::invalid("quads need a 4-fold frame field with one frame per face (symmetry " +
                                    std::to_string(field.symmetry) + ")");
    return result;
  }
  CutGraph& cg = result.cut;
  cg.frame.resize(nF);
  for (int t = 0; t < nF; ++t) {
    cg.frame[t].col(0) = field.frame[t][0];
    cg.frame[t].col(1) = field.frame[t][1];
    double det = cg.frame[t].determinant();
    if (!std::isfinite(det) || det <= 0) {
      result.status = Status::internal("frame of face " + std::to_string(t) +
                                       " is degenerate or not positively oriented (det " + std::to_string(det) + ")");
      return result;
    }
  }
  auto rbar = [&](int e) { return rotation(geometry.thetaBar[e]); };
  // Matching of the raw (uncombed) frames across every interior edge: the field's own period jumps
  // when it has them (in the connection it was solved in), else the Euclidean transport's best fit.
  // Both readings are tried when the field has its own, and the one with fewer singular vertices
  // is kept (ties: the field's): each edge where they disagree adds an opposite pair to one of them,
  // and the pairs the parameterization does not have to honour are the better reading of the frames.
  EdgeData<int> raw(nE, 0);
  for (int e = 0; e < nE; ++e) {
    Mesh::EdgeHandle eh(e);
    if (mesh.is_boundary(eh)) continue;
    int f0 = mesh.face_handle(mesh.halfedge_handle(eh, 0)).idx();
    int f1 = mesh.face_handle(mesh.halfedge_handle(eh, 1)).idx();
    raw[e] = bestMatching(cg.frame[f0], cg.frame[f1], rbar(e));
  }
  if (static_cast<int>(field.matching.size()) == nE) {
    EdgeData<int> own(nE, 0);
    for (int e = 0; e < nE; ++e)
      if (!mesh.is_boundary(Mesh::EdgeHandle(e))) own[e] = mod4(field.matching[e]);
    auto singularCount = [&](const EdgeData<int>& m) {
      int n = 0;
      for (int s : singularityIndices(mesh, m)) n += s != 0;
      return n;
    };
    if (singularCount(own) <= singularCount(raw)) raw = std::move(own);
  }

  // Combing along a breadth-first dual spanning tree, one tree per connected component.
  std::vector<int> comb(nF, -1);
  std::vector<bool> treeEdge(nE, false);
  for (int seed = 0; seed < nF; ++seed) {
    if (comb[seed] >= 0) continue;
    comb[seed] = 0;
    std::deque<int> queue{seed};
    while (!queue.empty()) {
      int t = queue.front();
      queue.pop_front();
      for (auto fh : mesh.fh_range(Mesh::FaceHandle(t))) {
        auto oh = mesh.opposite_halfedge_handle(fh);
        if (mesh.is_boundary(oh)) continue;
        int s = mesh.face_handle(oh).idx();
        if (comb[s] >= 0) continue;
        int e = mesh.edge_handle(fh).idx();
        treeEdge[e] = true;
        // Choose c_s so that the matching between the combed frames of t and s is 0: with
        // F'_t = F_t Rot(c_t), F_f1 ≈ R̄ F_f0 Rot(−m) becomes F'_f1 ≈ R̄ F'_f0 Rot(−(c_f0 + m − c_f1)).
        int f0 = mesh.face_handle(mesh.halfedge_handle(Mesh::EdgeHandle(e), 0)).idx();
        comb[s] = (f0 == t) ? mod4(comb[t] + raw[e]) : mod4(comb[t] - raw[e]);
        queue.push_back(s);
      }
    }
  }
  for (int t = 0; t < nF; ++t) cg.frame[t] = cg.frame[t] * quarterTurnMatrix(comb[t]);

  cg.rotation.assign(nE, 0);
  cg.cut.assign(nE, false);
  for (int e = 0; e < nE; ++e) {
    Mesh::EdgeHandle eh(e);
    if (mesh.is_boundary(eh)) continue;
    int f0 = mesh.face_handle(mesh.halfedge_handle(eh, 0)).idx();
    int f1 = mesh.face_handle(mesh.halfedge_handle(eh, 1)).idx();
    cg.rotation[e] = treeEdge[e] ? 0 : mod4(comb[f0] + raw[e] - comb[f1]);
    cg.cut[e] = !treeEdge[e];
  }

  // Singularities: the rotations around a vertex, crossed counter-clockwise, sum to its index·4 mod 4.
  cg.singularity = singularityIndices(mesh, cg.rotation);

  // Prune dangling branches: a cut edge whose endpoint has no other cut edge, is regular and
  // interior, is not needed to reach a singularity, a handle or the boundary.
  std::vector<int> degree(nV, 0);
  for (int e = 0; e < nE; ++e)
    if (cg.cut[e]) {
      auto h = mesh.halfedge_handle(Mesh::EdgeHandle(e), 0);
      ++degree[mesh.from_vertex_handle(h).idx()];
      ++degree[mesh.to_vertex_handle(h).idx()];
    }
  auto removable = [&](int v) {
    return degree[v] == 1 && cg.singularity[v] == 0 && !mesh.is_boundary(Mesh::VertexHandle(v));
  };
  std::deque<int> queue;
  for (int v = 0; v < nV; ++v)
    if (removable(v)) queue.push_back(v);
  while (!queue.empty()) {
    int v = queue.front();
    queue.pop_front();
    if (!removable(v)) continue;
    for (auto oh : mesh.voh_range(Mesh::VertexHandle(v))) {
      int e = mesh.edge_handle(oh).idx();
      if (!cg.cut[e]) continue;
      cg.cut[e] = false;
      if (cg.rotation[e] != 0) {
        result.status = Status::internal("cut graph pruning removed an edge with non-zero matching at vertex " +
                                         std::to_string(v));
        return result;
      }
      --degree[v];
      int w = mesh.to_vertex_handle(oh).idx();
      --degree[w];
      if (removable(w)) queue.push_back(w);
      break;
    }
  }
  return result;
}

}  // namespace mf
