// meshTopology: counts of a built Mesh — edges, boundary loops, connected components (faces
// joined through edges; for a manifold mesh the same as through vertices), Euler characteristic
// χ = V − E + F and genus per component g_c = (2 − χ_c − b_c) / 2, summed.
#pragma once
#include <cstddef>
#include <vector>

#include "core/mesh/mesh.h"

namespace mf {

struct MeshTopology {
  std::size_t vertices = 0, faces = 0, edges = 0;
  std::size_t boundary_loops = 0, components = 0;
  long euler_characteristic = 0;
  long genus = 0;
  std::vector<int> faceComponent;  // #F: component id of each face, 0 .. components-1
};

MeshTopology meshTopology(const Mesh& mesh);

}  // namespace mf
