#include "core/connection/connection_curvature.h"

#include <string>

namespace mf {

ConnectionCurvatureResult connectionCurvature(const Mesh& mesh, const Geometry& geometry,
                                              const Connection& connection) {
  ConnectionCurvatureResult r;
  const std::size_t nV = mesh.n_vertices(), nE = mesh.n_edges();
  if (geometry.angleDefect.size() != nV || geometry.thetaBar.size() != nE || connection.angle.size() != nE) {
    r.status = Status::invalid("connectionCurvature: geometry or connection does not belong to this mesh");
    return r;
  }
  r.curvature = geometry.angleDefect;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const int i = e.idx();
    const double corr = connection.angle[i] - geometry.thetaBar[i];
    // halfedge(e,1) leaves v1 = from_vertex(h1): CCW around v1 crosses f0 → f1 (+); around v0 it is f1 → f0.
    const int v0 = mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx();
    const int v1 = mesh.from_vertex_handle(mesh.halfedge_handle(e, 1)).idx();
    r.curvature[v1] += corr;
    r.curvature[v0] -= corr;
  }
  for (double k : r.curvature) r.total += k;
  return r;
}

}  // namespace mf
