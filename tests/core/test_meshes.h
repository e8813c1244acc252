// Which meshes a test runs over. The project's own examples/meshes always; ../shared/meshes
// (the extended suite) when that folder exists. Each call prints how many meshes it covers, so a
// run shows whether the extended suite ran.
#pragma once
#include <string>
#include <vector>

namespace mf::test {

enum class MeshSet {
  All,        // every well-formed mesh
  Closed,     // without boundary
  WithBoundary,
  Small,      // at most 30k faces (for the slower property tests)
  Messy,      // ../shared/meshes/messy (bad input)
};

std::vector<std::string> testMeshes(MeshSet set);
std::string examplesDir();
std::string sharedMeshesDir();  // empty when ../shared/meshes is absent
bool hasSharedMeshes();

}  // namespace mf::test
