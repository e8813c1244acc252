// bench_curvature: the curvature tensor (core/geometry/curvature_tensor.h) at the design's default
// radius, every face's own ball against the seeded interpolation, side by side on the same mesh:
// median wall and process CPU time of N runs of each (interleaved; CPU time is what to compare on a
// shared, loaded machine), and the distribution of the differences
// (principal curvatures relative to the mesh's typical curvature, directions in degrees where the
// face is clearly anisotropic), as one JSON line per mesh:
//   {"bench":"native","what":"curvature","mesh":"igea.obj","faces":268686,"radius":…,
//    "exact_s":…,"interpolated_s":…,"exact_cpu_s":…,"interpolated_cpu_s":…,"k_rel":{"p50":…,"p90":…,"p99":…,"max":…},"dir_deg":{…}}
//   bench_curvature [--runs N] [--radius-rel R] MESH...
// k_rel: |Δk| / (95th percentile of |k| over the mesh) for kmin and kmax together. dir_deg: angle
// between the kmax directions, over faces with |kmax − kmin| above the median of that gap (where
// the direction is defined well enough to compare). radius_plus_5pct: the same distributions for
// every face's own ball at a 5 % larger radius against the default, the estimator's own
// sensitivity to its neighbourhood, for scale.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "core/common/keep_freed_memory.h"
#include "core/common/timer.h"
#include "core/design/design.h"
#include "core/geometry/curvature_tensor.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

std::string distribution(const std::vector<double>& v) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "{\"p50\":%.3g,\"p90\":%.3g,\"p99\":%.3g,\"max\":%.3g}", quantile(v, 0.5),
                quantile(v, 0.9), quantile(v, 0.99), v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()));
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  int runs = 3;
  double radiusRel = mf::AutoConstraints{}.curvature_radius_rel;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--radius-rel") && i + 1 < argc) radiusRel = std::atof(argv[++i]);
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: bench_curvature [--runs N] [--radius-rel R] MESH...\n");
      return 2;
    } else meshes.push_back(argv[i]);
  }
  int failures = 0;
  for (const std::string& path : meshes) {
    const std::string name = path.substr(path.find_last_of('/') + 1);
    mf::LoadMeshResult loaded = mf::loadMeshFromFile(path);
    if (!loaded.status.ok()) {
      std::fprintf(stderr, "%s: %s\n", name.c_str(), loaded.status.message.c_str());
      ++failures;
      continue;
    }
    mf::GeometryOptions go;
    go.curvature_tensor = false;
    mf::GeometryResult g = mf::computeGeometry(loaded.mesh, go);
    if (!g.status.ok()) {
      std::fprintf(stderr, "%s: %s\n", name.c_str(), g.status.message.c_str());
      ++failures;
      continue;
    }
    mf::CurvatureTensorOptions exactOptions, seededOptions;
    exactOptions.radius = seededOptions.radius = radiusRel * g.geometry.bboxDiagonal;
    exactOptions.interpolate = false;
    std::vector<double> exactSeconds, seededSeconds, exactCpu, seededCpu;
    auto cpu = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
    mf::CurvatureTensorResult exact, seeded;
    for (int r = 0; r < runs; ++r) {  // alternating, so both see the same load
      mf::Timer te;
      double c = cpu();
      exact = mf::computeCurvatureTensor(loaded.mesh, g.geometry, exactOptions);
      exactSeconds.push_back(te.seconds());
      exactCpu.push_back(cpu() - c);
      mf::Timer ts;
      c = cpu();
      seeded = mf::computeCurvatureTensor(loaded.mesh, g.geometry, seededOptions);
      seededSeconds.push_back(ts.seconds());
      seededCpu.push_back(cpu() - c);
    }
    if (!exact.status.ok() || !seeded.status.ok()) {
      std::fprintf(stderr, "%s: curvature failed\n", name.c_str());
      ++failures;
      continue;
    }
    // The estimator's own sensitivity, for scale: every face's own ball at a 5 % larger radius.
    mf::CurvatureTensorOptions widerOptions = exactOptions;
    widerOptions.radius *= 1.05;
    const mf::CurvatureTensorResult wider = mf::computeCurvatureTensor(loaded.mesh, g.geometry, widerOptions);
    const std::size_t nF = exact.curvature.size();
    std::vector<double> magnitude, gap;
    for (const auto& pc : exact.curvature) {
      magnitude.push_back(std::abs(pc.kmin));
      magnitude.push_back(std::abs(pc.kmax));
      gap.push_back(pc.kmax - pc.kmin);
    }
    const double kScale = std::max(quantile(magnitude, 0.95), 1e-300), gapMedian = quantile(gap, 0.5);
    auto compare = [&](const mf::CurvatureTensorResult& other, std::vector<double>& kRel, std::vector<double>& dirDeg) {
      for (std::size_t t = 0; t < nF; ++t) {
        const auto &a = exact.curvature[t], &b = other.curvature[t];
        kRel.push_back(std::abs(a.kmin - b.kmin) / kScale);
        kRel.push_back(std::abs(a.kmax - b.kmax) / kScale);
        if (a.kmax - a.kmin > gapMedian)
          dirDeg.push_back(std::acos(std::min(1.0, std::abs(a.dmax.dot(b.dmax)))) * 180 / 3.14159265358979323846);
      }
    };
    std::vector<double> kRel, dirDeg, kRelWider, dirDegWider;
    compare(seeded, kRel, dirDeg);
    compare(wider, kRelWider, dirDegWider);
    std::printf("{\"bench\":\"native\",\"what\":\"curvature\",\"mesh\":\"%s\",\"faces\":%zu,\"radius\":%.6g,"
                "\"mean_edge\":%.6g,\"runs\":%d,\"exact_s\":%.4f,\"interpolated_s\":%.4f,\"exact_cpu_s\":%.4f,\"interpolated_cpu_s\":%.4f,\"k_scale\":%.6g,"
                "\"k_rel\":%s,\"dir_deg\":%s,\"radius_plus_5pct\":{\"k_rel\":%s,\"dir_deg\":%s}}\n",
                name.c_str(), nF, exactOptions.radius, g.geometry.meanEdgeLength, runs, quantile(exactSeconds, 0.5),
                quantile(seededSeconds, 0.5), quantile(exactCpu, 0.5), quantile(seededCpu, 0.5), kScale, distribution(kRel).c_str(), distribution(dirDeg).c_str(),
                distribution(kRelWider).c_str(), distribution(dirDegWider).c_str());
    std::fflush(stdout);
  }
  return failures ? 1 : 0;
}
