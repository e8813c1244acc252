#include "core/mesh/mesh_topology.h"

namespace mf {

MeshTopology meshTopology(const Mesh& mesh) {
  MeshTopology t;
  t.vertices = mesh.n_vertices();
  t.faces = mesh.n_faces();
  t.edges = mesh.n_edges();
  t.euler_characteristic = static_cast<long>(t.vertices) - static_cast<long>(t.edges) + static_cast<long>(t.faces);
  // components: breadth-first over faces across edges
  t.faceComponent.assign(t.faces, -1);
  std::vector<int> queue;
  for (auto f0 : mesh.faces()) {
    if (t.faceComponent[f0.idx()] >= 0) continue;
    const int c = static_cast<int>(t.components++);
    t.faceComponent[f0.idx()] = c;
    queue.assign(1, f0.idx());
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (auto h : mesh.fh_range(mesh.face_handle(queue[q]))) {
        auto g = mesh.face_handle(mesh.opposite_halfedge_handle(h));
        if (g.is_valid() && t.faceComponent[g.idx()] < 0) {
          t.faceComponent[g.idx()] = c;
          queue.push_back(g.idx());
        }
      }
  }
  // per component V, E, F, b
  std::vector<long> V(t.components, 0), E(t.components, 0), F(t.components, 0), B(t.components, 0);
  for (auto f : mesh.faces()) ++F[t.faceComponent[f.idx()]];
  auto componentOfHalfedge = [&](OpenMesh::HalfedgeHandle h) {
    auto f = mesh.face_handle(h);
    if (!f.is_valid()) f = mesh.face_handle(mesh.opposite_halfedge_handle(h));
    return f.is_valid() ? t.faceComponent[f.idx()] : -1;
  };
  for (auto e : mesh.edges()) {
    int c = componentOfHalfedge(mesh.halfedge_handle(e, 0));
    if (c >= 0) ++E[c];
  }
  for (auto v : mesh.vertices()) {
    auto h = mesh.halfedge_handle(v);
    if (!h.is_valid()) continue;
    int c = componentOfHalfedge(h);
    if (c >= 0) ++V[c];
  }
  std::vector<char> seen(mesh.n_halfedges(), 0);
  for (auto h0 : mesh.halfedges()) {
    if (!mesh.is_boundary(h0) || seen[h0.idx()]) continue;
    ++t.boundary_loops;
    int c = componentOfHalfedge(h0);
    if (c >= 0) ++B[c];
    auto h = h0;
    std::size_t guard = 0;  // a boundary loop has at most n_halfedges halfedges
    do {
      seen[h.idx()] = 1;
      h = mesh.next_halfedge_handle(h);
    } while (h != h0 && ++guard <= mesh.n_halfedges());
  }
  for (std::size_t c = 0; c < t.components; ++c) t.genus += (2 - (V[c] - E[c] + F[c]) - B[c]) / 2;
  return t;
}

}  // namespace mf
