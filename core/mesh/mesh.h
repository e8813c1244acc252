// The triangle mesh every stage reads: an OpenMesh triangle mesh with double-precision points.
// Only loadMesh() builds one, so every Mesh in core/ is a validated, manifold, consistently
// oriented triangle mesh without NaN coordinates or zero-area faces (see load_mesh.h).
// Element indices (face.idx(), edge.idx(), vertex.idx(), halfedge.idx()) index FaceData etc.
#pragma once
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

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

}  // namespace mf
