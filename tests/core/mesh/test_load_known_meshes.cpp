// Every known mesh loads with the counts of ../shared/meshes/README.md and
// examples/README.md (faces, vertices, boundary loops, components, Euler characteristic, genus).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "core/mesh/load_mesh.h"
#include "test_meshes.h"

namespace {

struct Expected {
  std::size_t faces, vertices, boundary_loops, components;
  long chi, genus;
  double bbox_diagonal;  // README's notes, 4 significant digits (a trailing zero dropped)
};

// The tables of ../shared/meshes/README.md (examples/ holds copies of cube, bob_small, spot).
const std::map<std::string, Expected>& expectedCounts() {
  static const std::map<std::string, Expected> e = {
      {"cat_head.obj", {248, 131, 1, 1, 1, 0, 2.996}},       {"cube.obj", {48, 26, 0, 1, 2, 0, 3.464}},
      {"bob_small.obj", {500, 250, 0, 1, 0, 1, 2.558}},      {"loop_strip.obj", {120, 120, 2, 1, 0, 0, 2.828}},
      {"fandisk.off", {14454, 7229, 0, 1, 2, 0, 7.616}},     {"rockerarm.obj", {20088, 10044, 0, 1, 0, 1, 1.165}},
      {"plate_holes.obj", {1252, 618, 0, 1, -8, 5, 366.5}},  {"camelhead.off", {22704, 11381, 1, 1, 1, 0, 1.248}},
      {"lilium.obj", {6590, 3389, 1, 1, 1, 0, 2.86}},       {"flat_plate_holes.off", {3646, 1936, 5, 1, -3, 0, 25.05}},
      {"bunny.off", {6966, 3485, 0, 1, 2, 0, 0.2504}},        {"spot.obj", {5856, 2930, 0, 1, 2, 0, 2.588}},
      {"dragon.off", {24984, 12494, 0, 1, 2, 0, 144.8}},     {"hele_shaw.obj", {5355, 3505, 1, 1, 1, 0, 5.27}},
      {"igea.obj", {268686, 134345, 0, 1, 2, 0, 0.1564}},     {"skull.obj", {100002, 49999, 0, 1, -2, 2, 20.38}},
  };
  return e;
}

TEST(LoadMesh, KnownMeshesHaveTheDocumentedCounts) {
  auto meshes = mf::test::testMeshes(mf::test::MeshSet::All);
  ASSERT_GE(meshes.size(), 3u);  // the three examples at least
  for (const auto& path : meshes) {
    SCOPED_TRACE(path);
    std::string name = std::filesystem::path(path).filename().string();
    auto it = expectedCounts().find(name);
    ASSERT_NE(it, expectedCounts().end()) << "no expected counts for " << name;
    const Expected& e = it->second;
    mf::LoadMeshResult r = mf::loadMeshFromFile(path);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_EQ(r.report.faces, e.faces);
    EXPECT_EQ(r.report.vertices, e.vertices);
    EXPECT_EQ(r.report.boundary_loops, e.boundary_loops);
    EXPECT_EQ(r.report.components, e.components);
    EXPECT_EQ(r.report.euler_characteristic, e.chi);
    EXPECT_EQ(r.report.genus, e.genus);
    EXPECT_EQ(r.mesh.n_faces(), e.faces);
    EXPECT_EQ(r.mesh.n_vertices(), e.vertices);
    // χ = V − E + F holds for the built mesh and the report alike.
    EXPECT_EQ(long(r.mesh.n_vertices()) - long(r.mesh.n_edges()) + long(r.mesh.n_faces()), e.chi);
    EXPECT_TRUE(r.report.problems.empty());
    // The README lists every known mesh as manifold, consistently oriented, all triangles, with
    // no degenerate or duplicate faces: nothing to repair.
    EXPECT_TRUE(r.report.repairs.empty()) << r.report.repairs.front().kind;
    // Rounded to 4 significant digits: |d - shown| <= half a unit in the 4th digit.
    const double unit4 = std::pow(10.0, std::floor(std::log10(e.bbox_diagonal)) - 3);
    EXPECT_NEAR(r.report.bbox_diagonal, e.bbox_diagonal, 0.5 * unit4 * (1 + 1e-9));
  }
}

}  // namespace
