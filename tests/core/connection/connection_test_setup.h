// Set-up shared by the GoogleTest connection suites (metric_connection_test, field_in_metric_test):
// a mesh with its geometry, and the fitted convergence order. GoogleTest assertions, so not for the
// benchmark (which includes connection_test_helpers.h only).
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"

namespace mf::test {

struct Loaded {
  Mesh mesh;
  Geometry geo;
};

inline Loaded loadWithGeometry(const LoadMeshResult& lm) {
  EXPECT_TRUE(lm.status.ok()) << lm.status.message;
  Loaded L;
  L.mesh = lm.mesh;
  GeometryResult gr = computeGeometry(L.mesh);
  EXPECT_TRUE(gr.status.ok()) << gr.status.message;
  L.geo = std::move(gr.geometry);
  return L;
}

inline Loaded loadFile(const std::string& path) { return loadWithGeometry(loadMeshFromFile(path)); }

// Least-squares slope of log(err) against log(h): the convergence order.
inline double fitOrder(const std::vector<double>& h, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(h.size());
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double x = std::log(h[i]), y = std::log(err[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace mf::test
