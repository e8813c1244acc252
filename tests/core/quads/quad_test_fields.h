// Meshes and fields shared by the quads suites (quads_test, parameterize_test, extract_quads_test,
// cut_graph_test).
#pragma once
#include <cmath>
#include <vector>

#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/seamless_map.h"

namespace mf::test {

// The map uv = (x, y) / h of a flat mesh: an integer-grid map whose iso-lines are the grid of
// spacing h (the square's sides at integers when h divides them).
inline SeamlessMap planarMap(const Mesh& mesh, double h) {
  SeamlessMap m;
  m.uv.resize(mesh.n_faces());
  for (auto f : mesh.faces()) {
    auto c = faceCorners(mesh, f);
    for (int k = 0; k < 3; ++k) {
      Vec3 p = vertexPosition(mesh, Mesh::VertexHandle(c[k]));
      m.uv[f.idx()][k] = Vec2(p.x() / h, p.y() / h);
    }
  }
  m.rotation.assign(mesh.n_edges(), 0);
  m.translation.assign(mesh.n_edges(), Vec2::Zero());
  m.cut.assign(mesh.n_edges(), false);
  return m;
}

// An n×n grid of squares over [0, size]² in the plane z = 0, each split in two triangles, the
// diagonal alternating so the triangulation does not line up with the grid.
inline Mesh flatGrid(int n, double size) {
  Mesh mesh;
  std::vector<Mesh::VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(mesh.add_vertex(Mesh::Point(size * i / n, size * j / n, 0)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      auto a = v[j * (n + 1) + i], b = v[j * (n + 1) + i + 1], c = v[(j + 1) * (n + 1) + i + 1],
           d = v[(j + 1) * (n + 1) + i];
      if ((i + j) % 2) mesh.add_face(a, b, c), mesh.add_face(a, c, d);
      else mesh.add_face(a, b, d), mesh.add_face(b, c, d);
    }
  return mesh;
}

// A cross field aligned with the world axes on an axis-aligned box: each face's frame is the two
// world axes that lie in its plane (in B̄_t coordinates), ordered so the frame is positively oriented.
// Its map is an exact integer grid.
inline FrameField axisAlignedField(const Mesh& mesh, const Geometry& g) {
  FrameField field;
  field.symmetry = 4;
  field.frame.resize(mesh.n_faces());
  field.angle.assign(mesh.n_faces(), 0);
  for (auto f : mesh.faces()) {
    int t = f.idx();
    const Vec3& n = g.normal[t];
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    Vec3 a = Vec3::Unit((axis + 1) % 3);
    Vec3 b = n.cross(a);  // in the plane, positively oriented with a
    field.frame[t][0] = Vec2(a.dot(g.e1[t]), a.dot(g.e2[t]));
    field.frame[t][1] = Vec2(b.dot(g.e1[t]), b.dot(g.e2[t]));
  }
  return field;
}

// Direction constraints (weight 1) along every boundary and feature edge, on the faces beside it.
inline std::vector<DirectionConstraint> featureAlignedConstraints(const Mesh& mesh, const Geometry& g) {
  std::vector<DirectionConstraint> constraints;
  for (auto e : mesh.edges()) {
    if (!g.boundary[e.idx()] && !g.feature[e.idx()]) continue;
    for (int side = 0; side < 2; ++side) {
      auto h = mesh.halfedge_handle(e, side);
      if (mesh.is_boundary(h)) continue;
      int f = mesh.face_handle(h).idx();
      auto a = mesh.point(mesh.from_vertex_handle(h)), b = mesh.point(mesh.to_vertex_handle(h));
      Vec3 d(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
      constraints.push_back({f, Vec2(d.dot(g.e1[f]), d.dot(g.e2[f])).normalized(), 1.0});
    }
  }
  return constraints;
}

}  // namespace mf::test
