// bench_connection: wall time of metricConnection (closed form, App. A) on meshes with a random smooth
// metric; median of 5 runs. Usage: bench_connection [MESH ...] (default: examples/meshes/spot.obj).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/connection/metric_connection.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "tests/core/connection/connection_test_helpers.h"

int main(int argc, char** argv) {
  std::vector<std::string> paths(argv + 1, argv + argc);
  if (paths.empty()) paths.push_back("examples/meshes/spot.obj");
  int failures = 0;
  for (const auto& path : paths) {
    mf::LoadMeshResult lm = mf::loadMeshFromFile(path);
    if (!lm.status.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), lm.status.message.c_str());
      ++failures;
      continue;
    }
    mf::GeometryResult gr = mf::computeGeometry(lm.mesh);
    if (!gr.status.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), gr.status.message.c_str());
      ++failures;
      continue;
    }
    const mf::Metric metric = mf::test::smoothRandomMetric(gr.geometry, 1, 1.0, 2.0);
    std::vector<double> times;
    mf::ConnectionResult r;
    for (int run = 0; run < 5; ++run) {
      r = mf::metricConnection(lm.mesh, gr.geometry, metric);
      if (!r.status.ok()) break;
      times.push_back(r.seconds);
    }
    if (!r.status.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), r.status.message.c_str());
      ++failures;
      continue;
    }
    std::sort(times.begin(), times.end());
    long large = 0;  // edges whose metric correction exceeds 1 rad (sliver triangles amplify it)
    for (std::size_t e = 0; e < r.connection.angle.size(); ++e)
      if (std::abs(r.connection.angle[e] - gr.geometry.thetaBar[e]) > 1) ++large;
    // The worst edge and the smallest corner angle of its two faces (slivers amplify corrections).
    int worst = 0;
    for (std::size_t e = 0; e < r.connection.angle.size(); ++e)
      if (std::abs(r.connection.angle[e] - gr.geometry.thetaBar[e]) >
          std::abs(r.connection.angle[worst] - gr.geometry.thetaBar[worst]))
        worst = static_cast<int>(e);
    double minAngle = 180;
    for (int side = 0; side < 2; ++side) {
      auto h = lm.mesh.halfedge_handle(lm.mesh.edge_handle(worst), side);
      if (lm.mesh.is_boundary(h)) continue;
      for (auto fh : lm.mesh.fh_range(lm.mesh.face_handle(h)))
        minAngle = std::min(minAngle, gr.geometry.cornerAngle[fh.idx()] * 180 / mf::kPi);
    }
    long nonSeries = 0;
    for (int k = 1; k < mf::kRationalCaseCount; ++k) nonSeries += r.segmentCases[k];
    std::printf("%-40s faces %8zu  metricConnection median %.4f s (min %.4f, max %.4f)  max correction %.3g rad, "
                "non-series segments %ld, edges with |correction| > 1 rad: %ld (worst edge's faces: min angle %.2f deg)\n",
                path.c_str(), lm.mesh.n_faces(), times[2], times.front(), times.back(), r.maxCorrection, nonSeries, large, minAngle);
  }
  return failures ? 1 : 0;
}
