#include "test_meshes.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;

namespace mf::test {

namespace {
// Properties of the meshes we know about (../shared/meshes/README.md and examples/meshes/README.md).
struct Known { bool boundary; long faces; };
const std::map<std::string, Known>& knownMeshes() {
  static const std::map<std::string, Known> k = {
      {"cat_head.obj", {true, 248}},        {"cube.obj", {false, 48}},
      {"bob_small.obj", {false, 500}},      {"loop_strip.obj", {true, 120}},
      {"fandisk.off", {false, 14454}},      {"rockerarm.obj", {false, 20088}},
      {"plate_holes.obj", {false, 1252}},   {"camelhead.off", {true, 22704}},
      {"lilium.obj", {true, 6590}},         {"flat_plate_holes.off", {true, 3646}},
      {"bunny.off", {false, 6966}},         {"spot.obj", {false, 5856}},
      {"dragon.off", {false, 24984}},       {"hele_shaw.obj", {true, 5355}},
      {"igea.obj", {false, 268686}},        {"skull.obj", {false, 100002}},
  };
  return k;
}
}  // namespace

std::string examplesDir() { return MF_EXAMPLES_DIR; }

std::string sharedMeshesDir() {
  std::string d = MF_SHARED_MESHES_DIR;
  std::error_code ec;
  return (!d.empty() && fs::is_directory(d, ec)) ? d : std::string();
}

bool hasSharedMeshes() { return !sharedMeshesDir().empty(); }

std::vector<std::string> testMeshes(MeshSet set) {
  std::vector<std::string> out;
  auto consider = [&](const fs::path& p) {
    std::string name = p.filename().string();
    auto it = knownMeshes().find(name);
    if (it == knownMeshes().end()) return;
    const Known& k = it->second;
    bool keep = set == MeshSet::All || (set == MeshSet::Closed && !k.boundary) ||
                (set == MeshSet::WithBoundary && k.boundary) || (set == MeshSet::Small && k.faces <= 30000);
    if (keep) out.push_back(p.string());
  };
  std::error_code ec;
  std::map<std::string, fs::path> byName;  // shared copy wins over the example copy of the same file
  for (auto& e : fs::directory_iterator(examplesDir(), ec)) byName[e.path().filename().string()] = e.path();
  std::string shared = sharedMeshesDir();
  if (set == MeshSet::Messy) {
    if (!shared.empty())
      for (auto& e : fs::directory_iterator(fs::path(shared) / "messy", ec)) out.push_back(e.path().string());
  } else {
    if (!shared.empty())
      for (auto& e : fs::directory_iterator(shared, ec)) byName[e.path().filename().string()] = e.path();
    for (auto& [name, path] : byName) consider(path);
  }
  std::sort(out.begin(), out.end());
  std::printf("[meshes] %zu mesh(es) covered (%s)\n", out.size(),
              shared.empty() ? "examples only: ../shared/meshes absent" : "examples + ../shared/meshes");
  return out;
}

}  // namespace mf::test
