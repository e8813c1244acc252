// validateMesh: the checks and repairs of load_mesh.h's policy, run on a parser's triangle soup
// before any Mesh is built (OpenMesh's add_face refuses non-manifold input without saying why, so
// everything it would refuse is found here first, with names and counts).
// Order: nonfinite_coordinate, bad_index (refuse) → degenerate_face, duplicate_face (remove) →
// empty → nonmanifold_edge, nonmanifold_vertex (refuse) → orientation by breadth-first flipping
// per component (inconsistent_orientation repaired, nonorientable refused) → unreferenced_vertex
// (compacted). Internal to core/mesh.
#pragma once
#include <array>
#include <vector>

#include "core/mesh/triangle_soup.h"

namespace mf {

struct ValidateMeshResult {
  Status status;
  std::vector<Vec3> positions;                 // #V' kept vertices (compacted)
  std::vector<std::array<int, 3>> triangles;   // #T' by 3, consistently oriented per component
  std::vector<long> inputVertex;               // #V': input vertex index of each kept vertex
  std::vector<long> inputTriangle;             // #T': soup triangle index of each kept triangle
  double bbox_diagonal = 0;                    // of the referenced input vertices
  std::vector<MeshProblem> problems;           // refused
  std::vector<MeshProblem> repairs;            // repaired
};

ValidateMeshResult validateMesh(const TriangleSoup& soup, const LoadMeshOptions& options);

}  // namespace mf
