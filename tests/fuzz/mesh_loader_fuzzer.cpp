// libFuzzer harness: mf::loadMeshFromBuffer on arbitrary bytes, once under each format name
// (".obj", ".off", ".ply", ".stl") and once unnamed (content sniffing). Besides the sanitizers'
// checks (memory errors, UB, leaks, >2 GB RSS, >5 s per input), it asserts the loader's contract
// (load_mesh.h, docs/bad-input.md): a refusal is InvalidInput with one printable line that starts
// with the kind of the first problem in the report ("truncated: ..."); an accepted mesh is
// non-empty, its report agrees with the mesh, and every coordinate is finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/mesh/load_mesh.h"

namespace {

void check(bool ok) {
  if (!ok) std::abort();  // libFuzzer saves the input that got here as a crash
}

void loadOnce(const std::uint8_t* data, std::size_t size, const char* name) {
  mf::LoadMeshOptions options;
  options.max_faces = 1'000'000;  // a 64 KB input cannot describe more faces
  mf::LoadMeshResult r = mf::loadMeshFromBuffer(data, size, name, options);
  if (!r.status.ok()) {
    check(r.status.code == mf::StatusCode::InvalidInput);
    check(!r.report.problems.empty());
    const std::string& kind = r.report.problems.front().kind;
    check(r.status.message.size() > kind.size() + 2 && r.status.message.rfind(kind + ": ", 0) == 0);
    for (char c : r.status.message) check(c >= 0x20 && c < 0x7f);  // one line, nothing a terminal interprets
    return;
  }
  check(r.mesh.n_faces() > 0);
  check(r.report.faces == r.mesh.n_faces());
  check(r.report.vertices == r.mesh.n_vertices());
  for (auto v : r.mesh.vertices()) {
    const auto& p = r.mesh.point(v);
    check(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const char* name : {"input.obj", "input.off", "input.ply", "input.stl", "input"}) loadOnce(data, size, name);
  return 0;
}
