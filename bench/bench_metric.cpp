// bench_metric: Table-1-style rows for the metric stage (paper Sec. 5, Table 1).
//   bench_metric [--auto curvature,features,boundary,sizing] [--max-iter N] MESH...
// Prints per mesh: #T, constraint counts per type, iterations, time (constraints / metric), S_δ, θ_δ,
// alignment error p50/p90 (initial → final), peak resident memory (getrusage, whole process so far).
#include <sys/resource.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/common/timer.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"

namespace {

double peakMemoryMB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kilobytes
}

}  // namespace

int main(int argc, char** argv) {
  mf::Design design;
  mf::MetricOptions mopt;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--auto" && i + 1 < argc) {
      const std::string list = argv[++i];
      design.autos.curvature = list.find("curvature") != std::string::npos;
      design.autos.features = list.find("features") != std::string::npos;
      design.autos.boundary = list.find("boundary") != std::string::npos;
      design.autos.feature_sizing = list.find("sizing") != std::string::npos;
    } else if (a == "--max-iter" && i + 1 < argc) {
      mopt.max_iterations = std::atoi(argv[++i]);
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: bench_metric [--auto curvature,features,boundary,sizing] [--max-iter N] MESH...\n");
      return 0;
    } else {
      paths.push_back(a);
    }
  }
  if (paths.empty()) {
    std::fprintf(stderr, "bench_metric: no mesh given (see --help)\n");
    return 2;
  }
  std::printf("%-22s %8s %6s %6s %6s %6s %6s %5s %5s %8s %8s %9s %9s %19s %8s %s\n", "mesh", "#T", "S_s", "dbl",
              "len", "ang", "A_c", "it", "conv", "t_cons", "t_metric", "S_d(%)", "th_d(deg)", "align p50/p90",
              "peakMB", "status");
  for (const std::string& path : paths) {
    mf::LoadMeshResult lm = mf::loadMeshFromFile(path);
    if (!lm.status.ok()) {
      std::printf("%-22s load failed: %s\n", path.c_str(), lm.status.message.c_str());
      continue;
    }
    mf::GeometryResult gr = mf::computeGeometry(lm.mesh);
    if (!gr.status.ok()) {
      std::printf("%-22s geometry failed: %s\n", path.c_str(), gr.status.message.c_str());
      continue;
    }
    mf::Timer tc;
    const mf::MetricConstraintsResult cr = mf::buildMetricConstraints(lm.mesh, gr.geometry, design);
    const double tCons = tc.seconds();
    if (!cr.status.ok()) {
      std::printf("%-22s constraints failed: %s\n", path.c_str(), cr.status.message.c_str());
      continue;
    }
    const mf::MetricConstraints& c = cr.constraints;
    const mf::MetricResult r = mf::optimizeMetric(lm.mesh, gr.geometry, c, mopt);
    const char* name = std::strrchr(path.c_str(), '/');
    char align[64];
    std::snprintf(align, sizeof align, "%.3g/%.3g", r.alignment_error_p50, r.alignment_error_p90);
    std::printf("%-22s %8zu %6zu %6zu %6zu %6zu %6zu %5d %5s %8.3f %8.3f %9.3g %9.3g %19s %8.1f %s%s\n",
                name ? name + 1 : path.c_str(), lm.mesh.n_faces(), c.scales.size(), c.doubles.size(), c.lengths.size(),
                c.angles.size(), c.curves.size(), r.iterations, r.converged ? "yes" : "no", tCons, r.time_s,
                r.size_deviation_pct, r.angle_deviation_deg, align, peakMemoryMB(),
                mf::statusCodeName(r.status.code), r.linear ? " (linear)" : "");
    if (!std::isnan(r.alignment_error_initial_p50))
      std::printf("%-22s   alignment error with g = I: p50 %.3g p90 %.3g; energy %.4g -> %.4g\n", "",
                  r.alignment_error_initial_p50, r.alignment_error_initial_p90, r.energy_initial, r.energy_final);
    else
      std::printf("%-22s   energy %.4g -> %.4g\n", "", r.energy_initial, r.energy_final);
    std::fflush(stdout);
  }
  return 0;
}
