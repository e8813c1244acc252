// The triangle mesh every stage reads: an OpenMesh triangle mesh with double-precision points.
// Only loadMesh() builds one, so every Mesh in core/ is a validated, manifold, consistently
// oriented triangle mesh without NaN coordinates or zero-area faces (see load_mesh.h).
// Element indices (face.idx(), edge.idx(), vertex.idx(), halfedge.idx()) index FaceData etc.
#pragma once
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <array>

namespace mf {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status);
};

using Mesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

// The three vertices of face f in corner order: corner k is from_vertex of the k-th halfedge
// starting at halfedge(f). Per-corner geometry (Geometry::cornerUV, SeamlessMap::uv, the UV export)
// uses this order. OpenMesh's fv_range starts one corner later (at to_vertex(halfedge(f))); the
// index buffer handed to the browser and the barycentric coordinates of design files use fv_range
// order (design.h).
inline std::array<int, 3> faceCorners(const Mesh& mesh, Mesh::FaceHandle f) {
  auto h0 = mesh.halfedge_handle(f);
  auto h1 = mesh.next_halfedge_handle(h0);
  return {mesh.from_vertex_handle(h0).idx(), mesh.from_vertex_handle(h1).idx(), mesh.to_vertex_handle(h1).idx()};
}

}  // namespace mf
