#include "core/field/field_indices.h"

#include <cmath>
#include <string>

namespace mf {

namespace {

double argOf(const Vec2& v) { return std::atan2(v.y(), v.x()); }

}  // namespace

FieldIndicesResult fieldIndices(const Mesh& mesh, const Geometry& geometry, const Connection& connection,
                                const FaceData<double>& alpha, int symmetry) {
  FieldIndicesResult r;
  const int F = static_cast<int>(mesh.n_faces());
  const int E = static_cast<int>(mesh.n_edges());
  const int V = static_cast<int>(mesh.n_vertices());
  if (symmetry < 1) {
    r.status = Status::invalid("field indices: symmetry must be >= 1");
    return r;
  }
  if (static_cast<int>(alpha.size()) != F || static_cast<int>(connection.toBasis.size()) != F ||
      static_cast<int>(connection.angle.size()) != E || static_cast<int>(geometry.thetaBar.size()) != E ||
      static_cast<int>(geometry.angleDefect.size()) != V || static_cast<int>(geometry.e1.size()) != F) {
    r.status = Status::internal("field indices: field, connection and geometry sizes do not match the mesh");
    return r;
  }
  const double N = symmetry;

  // φ_t = N α_t and the jump d_e across each interior edge, from f0 to f1.
  FaceData<double> phi(F);
  for (int t = 0; t < F; ++t) phi[t] = N * alpha[t];
  EdgeData<double> jump(E, 0.0);
  for (int e = 0; e < E; ++e) {
    const auto eh = mesh.edge_handle(e);
    if (mesh.is_boundary(eh)) continue;
    const int f0 = mesh.face_handle(mesh.halfedge_handle(eh, 0)).idx();
    const int f1 = mesh.face_handle(mesh.halfedge_handle(eh, 1)).idx();
    jump[e] = wrapAngle(phi[f1] - phi[f0] - N * connection.angle[e]);
  }

  // β per boundary halfedge (interior side): misalignment with the boundary tangent, and ρ, the
  // rotation toBasis applies to that tangent.
  auto beta = [&](Mesh::HalfedgeHandle h, double& rho) {
    const int t = mesh.face_handle(h).idx();
    const Vec2 T = halfedgeInFace(mesh, geometry, h, t);
    const Vec2 Tg = connection.toBasis[t] * T;
    rho = wrapAngle(argOf(Tg) - argOf(T));
    return wrapAngle(phi[t] - N * argOf(Tg));
  };

  r.index.assign(V, 0);
  for (int v = 0; v < V; ++v) {
    const auto vh = mesh.vertex_handle(v);
    // Start halfedge: for a boundary vertex the outgoing interior-side boundary halfedge v→w0
    // (face valid, opposite face invalid); for an interior vertex any outgoing halfedge.
    Mesh::HalfedgeHandle start;
    bool boundary = false;
    for (auto h : mesh.voh_range(vh)) {
      if (!start.is_valid()) start = h;
      if (!mesh.is_boundary(h) && mesh.is_boundary(mesh.opposite_halfedge_handle(h))) {
        start = h;
        boundary = true;
        break;
      }
    }
    if (!start.is_valid()) continue;  // isolated vertex (a Mesh from loadMesh has none)
    double sum = 0;      // Σ s·d_e + (boundary) β_out − β_in
    double K = geometry.angleDefect[v];
    // Walk counter-clockwise: the next outgoing halfedge is opposite(prev(h)); it crosses edge(h')
    // from face(h) into face(h').
    Mesh::HalfedgeHandle h = start;
    int guard = 0;
    while (true) {
      if (mesh.is_boundary(h)) break;  // reached the outgoing boundary halfedge v→w_k
      const Mesh::HalfedgeHandle next = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));
      if (mesh.is_boundary(next)) {
        // h's face is t_last; the incoming boundary edge w_k→v is opposite(next), interior side.
        h = next;
        break;
      }
      const int e = mesh.edge_handle(next).idx();
      const int from = mesh.face_handle(h).idx();
      const double s = (mesh.face_handle(mesh.halfedge_handle(mesh.edge_handle(e), 0)).idx() == from) ? 1.0 : -1.0;
      sum += s * jump[e];
      K += s * (connection.angle[e] - geometry.thetaBar[e]);
      h = next;
      if (h == start) break;
      if (++guard > 1 << 20) {
        r.status = Status::internal("field indices: vertex " + std::to_string(v) + " has a non-terminating fan");
        return r;
      }
    }
    if (boundary) {
      double rhoOut = 0, rhoIn = 0;
      const double betaOut = beta(start, rhoOut);
      const double betaIn = beta(mesh.opposite_halfedge_handle(h), rhoIn);
      sum += betaOut - betaIn;
      K += rhoOut - rhoIn;
    }
    const double index = (sum + N * K) / (2 * kPi);
    const double rounded = std::round(index);
    if (!(std::abs(index - rounded) <= kIndexTolerance)) {
      r.status = Status::internal("field indices: vertex " + std::to_string(v) + " has non-integer index " +
                                  std::to_string(index) + " (connection inconsistent with the angle defect)");
      return r;
    }
    r.index[v] = static_cast<int>(rounded);
    r.indexSum += r.index[v];
    if (r.index[v] != 0) r.singularities.push_back(Singularity{v, r.index[v], boundary});
  }
  return r;
}

}  // namespace mf
