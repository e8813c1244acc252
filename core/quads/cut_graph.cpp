#include "core/quads/cut_graph.h"

#include <deque>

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
        // Choose c_s so that the matching between the combed frames of t and s is 0.
        int f0 = mesh.face_handle(mesh.halfedge_handle(Mesh::EdgeHandle(e), 0)).idx();
        Mat2 Ft = cg.frame[t] * quarterTurnMatrix(comb[t]);
        int r = (f0 == t) ? bestMatching(Ft, cg.frame[s], rbar(e)) : bestMatching(cg.frame[s], Ft, rbar(e));
        // f0 == t: F_s ≈ R̄ F_t Rot(−r) → combed F_s Rot(r) matches. Otherwise F_t ≈ R̄ F_s Rot(−r).
        comb[s] = (f0 == t) ? mod4(r) : mod4(-r);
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
    cg.rotation[e] = treeEdge[e] ? 0 : bestMatching(cg.frame[f0], cg.frame[f1], rbar(e));
    cg.cut[e] = !treeEdge[e];
  }

  // Singularities: the rotations around a vertex, crossed counter-clockwise, sum to its index·4 mod 4.
  cg.singularity.assign(nV, 0);
  for (int v = 0; v < nV; ++v) {
    Mesh::VertexHandle vh(v);
    if (mesh.is_boundary(vh)) continue;
    int sum = 0;
    for (auto oh : mesh.voh_range(vh)) {
      // Going CCW around v we cross the edge of prev(oh) from face(oh) to the next face.
      auto crossed = mesh.prev_halfedge_handle(oh);
      int e = mesh.edge_handle(crossed).idx();
      int from = mesh.face_handle(oh).idx();
      int f0 = mesh.face_handle(mesh.halfedge_handle(Mesh::EdgeHandle(e), 0)).idx();
      sum += (from == f0) ? cg.rotation[e] : -cg.rotation[e];
    }
    int s = mod4(sum);
    cg.singularity[v] = s == 3 ? -1 : s;  // 1 ↔ +1/4 turn, 3 ↔ −1/4, 2 ↔ ±1/2
  }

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
