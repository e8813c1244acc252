// bench_connection: wall time of metricConnection (closed form, App. A) and of the field solve in it
// (Sec. 4.3), medians; with the curvature metric also how well the field follows the principal
// directions and what the sliver guard does.
//   bench_connection [--metric random|curvature] [--symmetry N] [--runs N] [--json] [--curvature-weight W]
//                    [--no-confidence] [MESH ...]
//   --metric random     (default) a random smooth metric; times metricConnection only
//   --metric curvature  the autos.curvature metric (optimizeMetric, not timed), then connection + the
//                       field with the curvature directions fed (designFieldConstraints), timed
//   --curvature-weight W, --no-confidence   FieldConstraintsOptions for the curvature directions
//   --json              one JSON line per mesh, {"bench":"native","what":"connection_field",...}, the
//                       shape of bench/wasm_bench.mjs's lines (wasm: timings_s.connection + .field)
// Default mesh: examples/meshes/spot.obj.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/common/keep_freed_memory.h"
#include "core/common/timer.h"
#include "core/connection/metric_connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "core/pipeline/design_field_constraints.h"
#include "tests/core/connection/connection_test_helpers.h"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Percentile p (0..1) of the g-angle error (deg) between each curvature constraint and the field's
// nearest vector, constraints weighted by their weight.
struct Alignment {
  double p50 = 0, p90 = 0, mean = 0;
};
Alignment alignment(const mf::FieldConstraintsResult& fc, const mf::Connection& c, const mf::FrameField& f, int N) {
  std::vector<std::pair<double, double>> e;  // (error, weight)
  double W = 0, sum = 0;
  for (const mf::DirectionConstraint& k : fc.constraints) {
    const mf::Vec2 u = c.toBasis[k.face] * k.direction;
    const double err = std::abs(mf::wrapAngle(N * (f.angle[k.face] - std::atan2(u.y(), u.x())))) / N * 180 / mf::kPi;
    e.push_back({err, k.weight});
    W += k.weight;
    sum += k.weight * err;
  }
  Alignment a;
  if (!(W > 0)) return a;
  std::sort(e.begin(), e.end());
  double acc = 0;
  bool got50 = false;
  for (const auto& [err, w] : e) {
    acc += w;
    if (!got50 && acc >= 0.5 * W) a.p50 = err, got50 = true;
    if (acc >= 0.9 * W) { a.p90 = err; break; }
  }
  a.mean = sum / W;
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  std::vector<std::string> paths;
  std::string metricKind = "random";
  int N = 4, runs = 5;
  bool json = false;
  mf::FieldConstraintsOptions fco;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--metric") && i + 1 < argc) metricKind = argv[++i];
    else if (!std::strcmp(argv[i], "--symmetry") && i + 1 < argc) N = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--json")) json = true;
    else if (!std::strcmp(argv[i], "--curvature-weight") && i + 1 < argc) fco.curvature_weight = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-confidence")) fco.curvature_confidence = false;
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: bench_connection [--metric random|curvature] [--symmetry N] [--runs N] [--json] [--curvature-weight W] [--no-confidence] [MESH ...]\n");
      return 2;
    } else paths.push_back(argv[i]);
  }
  if (metricKind != "random" && metricKind != "curvature") {
    std::fprintf(stderr, "bench_connection: --metric must be random or curvature\n");
    return 2;
  }
  if (paths.empty()) paths.push_back("examples/meshes/spot.obj");
  int failures = 0;
  for (const auto& path : paths) {
    const std::string name = path.substr(path.find_last_of('/') + 1);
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
    const mf::Geometry& geo = gr.geometry;
    mf::Design design;
    design.autos.curvature = true;
    design.params.symmetry = N;
    mf::Metric metric;
    double metricSeconds = 0;
    if (metricKind == "random") {
      metric = mf::test::smoothRandomMetric(geo, 1, 1.0, 2.0);
    } else {
      mf::MetricConstraintsResult mc = mf::buildMetricConstraints(lm.mesh, geo, design);
      if (!mc.status.ok()) {
        std::fprintf(stderr, "%s: %s\n", path.c_str(), mc.status.message.c_str());
        ++failures;
        continue;
      }
      mf::MetricResult m = mf::optimizeMetric(lm.mesh, geo, mc.constraints);
      metricSeconds = m.time_s;
      metric = std::move(m.metric);
    }
    std::vector<double> times;
    mf::ConnectionResult r;
    for (int run = 0; run < runs; ++run) {
      r = mf::metricConnection(lm.mesh, geo, metric);
      if (!r.status.ok()) break;
      times.push_back(r.seconds);
    }
    if (!r.status.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), r.status.message.c_str());
      ++failures;
      continue;
    }
    // The same connection without the sliver guard / the boundary extrapolation, for comparison.
    mf::ConnectionOptions noGuard;
    noGuard.max_gradient_ratio = 0;
    const mf::ConnectionResult raw = mf::metricConnection(lm.mesh, geo, metric, noGuard);
    long large = 0, largeRaw = 0;  // edges whose metric correction exceeds 1 rad
    for (std::size_t e = 0; e < r.connection.angle.size(); ++e) {
      large += std::abs(r.connection.angle[e] - geo.thetaBar[e]) > 1;
      largeRaw += std::abs(raw.connection.angle[e] - geo.thetaBar[e]) > 1;
    }
    long nonSeries = 0;
    for (int k = 1; k < mf::kRationalCaseCount; ++k) nonSeries += r.segmentCases[k];
    const double tConn = median(times);
    if (metricKind == "random") {
      if (json)
        std::printf("{\"bench\":\"native\",\"what\":\"connection\",\"mesh\":\"%s\",\"faces\":%zu,\"runs\":%d,\"median_s\":%.6f}\n",
                    name.c_str(), lm.mesh.n_faces(), runs, tConn);
      else
        std::printf("%-16s faces %7zu  metricConnection median %.4f s  max correction %.3g rad (unguarded %.3g), "
                    "edges > 1 rad: %ld (unguarded %ld), guarded faces %ld, non-series segments %ld\n",
                    name.c_str(), lm.mesh.n_faces(), tConn, r.maxCorrection, raw.maxCorrection, large, largeRaw,
                    r.guardedFaces, nonSeries);
      continue;
    }
    // Field with the curvature directions, and (for comparison) without them.
    mf::FieldConstraintsResult fc = mf::designFieldConstraints(lm.mesh, geo, design, fco);
    if (!fc.status.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), fc.status.message.c_str());
      ++failures;
      continue;
    }
    mf::FieldOptions fo;
    fo.symmetry = N;
    std::vector<double> tf;
    mf::FieldResult f;
    for (int run = 0; run < std::max(1, runs / 2 + 1); ++run) {
      f = mf::solveField(lm.mesh, geo, r.connection, fc.constraints, fo);
      if (!f.status.ok()) break;
      tf.push_back(f.seconds);
    }
    if (!f.status.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), f.status.message.c_str());
      ++failures;
      continue;
    }
    const double tField = median(tf);
    if (json) {
      std::printf("{\"bench\":\"native\",\"what\":\"connection_field\",\"mesh\":\"%s\",\"faces\":%zu,\"runs\":%d,"
                  "\"median_s\":%.6f,\"connection_s\":%.6f,\"field_s\":%.6f}\n",
                  name.c_str(), lm.mesh.n_faces(), runs, tConn + tField, tConn, tField);
      continue;
    }
    const Alignment a = alignment(fc, r.connection, f.field, N);
    const mf::FieldResult plain = mf::solveField(lm.mesh, geo, r.connection, {}, fo);
    const Alignment b = alignment(fc, r.connection, plain.field, N);
    const mf::FieldResult unguarded = mf::solveField(lm.mesh, geo, raw.connection, fc.constraints, fo);
    std::printf("%-16s faces %7zu N=%d  metric %.2f s  connection %.4f s  field %.4f s  (sum %.4f s)\n"
                "    curvature constraints %d; alignment to principal dirs (g-angle, weighted) p50 %.2f p90 %.2f mean %.2f deg;"
                " metric only (no directions): p50 %.2f p90 %.2f mean %.2f deg\n"
                "    singularities %zu (metric only %zu, unguarded connection %zu); max correction %.3g rad (unguarded %.3g),"
                " edges > 1 rad %ld (unguarded %ld), guarded faces %ld\n",
                name.c_str(), lm.mesh.n_faces(), N, metricSeconds, tConn, tField, tConn + tField, fc.curvatureConstraints,
                a.p50, a.p90, a.mean, b.p50, b.p90, b.mean, f.field.singularities.size(), plain.field.singularities.size(),
                unguarded.field.singularities.size(), r.maxCorrection, raw.maxCorrection, large, largeRaw, r.guardedFaces);
  }
  return failures ? 1 : 0;
}
