#include "core/mesh/build_mesh.h"

#include <string>

namespace mf {

BuildMeshResult buildMesh(const ValidateMeshResult& soup) {
  BuildMeshResult r;
  r.mesh.reserve(soup.positions.size(), soup.positions.size() + soup.triangles.size(), soup.triangles.size());
  for (const Vec3& p : soup.positions) r.mesh.add_vertex(Mesh::Point(p.x(), p.y(), p.z()));
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    const auto& f = soup.triangles[t];
    auto fh = r.mesh.add_face(r.mesh.vertex_handle(f[0]), r.mesh.vertex_handle(f[1]), r.mesh.vertex_handle(f[2]));
    if (!fh.is_valid()) {
      // validateMesh rules out everything add_face refuses; reaching this is a bug.
      r.status = Status::internal("OpenMesh refused triangle " + std::to_string(t) + " after validation");
      return r;
    }
  }
  return r;
}

}  // namespace mf
