// bench_load: loads each given mesh N times (parse + validate + build OpenMesh + topology) and
// prints the median wall time and the median process CPU time per mesh (CPU time is what to
// compare on a shared, loaded machine). Used by `npm run bench`.
//   bench_load [-n N] [--json] MESH...
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/common/keep_freed_memory.h"
#include "core/common/timer.h"
#include "core/mesh/load_mesh.h"

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  int repeat = 5;
  bool json = false;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "-n") && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--json")) {
      json = true;
    } else if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::printf("usage: bench_load [-n N] [--json] MESH...\n");
      return 0;
    } else {
      meshes.push_back(argv[i]);
    }
  }
  if (meshes.empty()) {
    std::fprintf(stderr, "usage: bench_load [-n N] [--json] MESH...\n");
    return 2;
  }
  int failures = 0;
  if (json) std::printf("{\"benchmark\": \"load\", \"repeat\": %d, \"meshes\": [\n", repeat);
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    std::vector<double> seconds, cpu;
    std::size_t faces = 0;
    std::string error;
    for (int k = 0; k < repeat; ++k) {
      mf::Timer timer;
      const std::clock_t c0 = std::clock();
      mf::LoadMeshResult r = mf::loadMeshFromFile(meshes[m]);
      cpu.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC);
      seconds.push_back(timer.seconds());
      if (!r.status.ok()) {
        error = r.status.message;
        break;
      }
      faces = r.report.faces;
    }
    std::sort(seconds.begin(), seconds.end());
    std::sort(cpu.begin(), cpu.end());
    const double median = seconds[seconds.size() / 2], medianCpu = cpu[cpu.size() / 2];
    if (!error.empty()) {
      ++failures;
      std::fprintf(stderr, "bench_load: %s: %s\n", meshes[m].c_str(), error.c_str());
    }
    if (json)
      std::printf("  {\"mesh\": \"%s\", \"faces\": %zu, \"median_s\": %.6f, \"median_cpu_s\": %.6f, \"ok\": %s}%s\n",
                  meshes[m].c_str(), faces, median, medianCpu, error.empty() ? "true" : "false", m + 1 < meshes.size() ? "," : "");
    else
      std::printf("%-50s %9zu faces  median %.4f s wall, %.4f s cpu  (%d runs)\n", meshes[m].c_str(), faces,
                  median, medianCpu, repeat);
  }
  if (json) std::printf("]}\n");
  return failures ? 2 : 0;
}
