// Every design in examples/designs parses against the mesh it is written for, and survives the
// designToJson round trip. The mesh is named by the design's file name prefix
// (spot-*.json → spot.obj, bob-*.json → bob_small.obj, cube-*.json → cube.obj).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "core/design/parse_design.h"
#include "core/mesh/load_mesh.h"
#include "test_meshes.h"

namespace mf {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The face count of the mesh as the loader delivers it (the ids a design refers to are those).
long loadedFaceCount(const fs::path& p) {
  LoadMeshResult r = loadMeshFromFile(p.string());
  EXPECT_TRUE(r.status.ok()) << p << ": " << r.status.message;
  return r.status.ok() ? static_cast<long>(r.mesh.n_faces()) : 0;
}

TEST(ExampleDesigns, ParseAgainstTheirMeshAndRoundTrip) {
  const std::map<std::string, std::string> meshOf = {
      {"spot", "spot.obj"}, {"bob", "bob_small.obj"}, {"cube", "cube.obj"}};
  fs::path designs = fs::path(test::examplesDir()) / ".." / "designs";
  int count = 0;
  for (const auto& e : fs::directory_iterator(designs)) {
    if (e.path().extension() != ".json") continue;
    std::string stem = e.path().stem().string();
    auto it = meshOf.find(stem.substr(0, stem.find('-')));
    ASSERT_NE(it, meshOf.end()) << stem << ": name does not start with a known mesh";
    long faces = loadedFaceCount(fs::path(test::examplesDir()) / it->second);
    ASSERT_GT(faces, 0);
    DesignResult r = parseDesign(readText(e.path()), faces);
    ASSERT_TRUE(r.status.ok()) << e.path() << ": " << r.status.message;
    DesignResult again = parseDesign(designToJson(r.design), faces);
    ASSERT_TRUE(again.status.ok()) << again.status.message;
    EXPECT_TRUE(again.design == r.design) << e.path();
    // An example that carries nothing would test nothing.
    const Design& d = r.design;
    EXPECT_TRUE(d.autos.features || d.autos.boundary || d.autos.curvature || !d.scales.empty() ||
                !d.directions.empty() || !d.frames.empty() || !d.curves.empty() || !d.angles.empty())
        << e.path();
    ++count;
  }
  EXPECT_GE(count, 3);
}

TEST(ExampleDesigns, FaceIdsAreCheckedAgainstTheMesh) {
  // The same spot design against a smaller mesh (cube: 48 faces) must be refused by face id.
  fs::path p = fs::path(test::examplesDir()) / ".." / "designs" / "spot-directions.json";
  DesignResult r = parseDesign(readText(p), loadedFaceCount(fs::path(test::examplesDir()) / "cube.obj"));
  ASSERT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message.find("is not a face (mesh has 48)"), std::string::npos) << r.status.message;
}

}  // namespace
}  // namespace mf
