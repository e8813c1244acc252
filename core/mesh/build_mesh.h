// buildMesh: the OpenMesh Mesh of a validated soup (validateMesh succeeded: manifold,
// consistently oriented, no degenerate faces). Vertex i and face t of the Mesh are vertex i and
// triangle t of the soup. Internal to core/mesh.
#pragma once
#include "core/mesh/validate_mesh.h"

namespace mf {

struct BuildMeshResult {
  Status status;
  Mesh mesh;
};

BuildMeshResult buildMesh(const ValidateMeshResult& soup);

}  // namespace mf
