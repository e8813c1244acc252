// Set-up and checks the metric suites share.
#pragma once
#include <gtest/gtest.h>

#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf::test {

// The mesh's Euclidean geometry; a failure fails the calling test.
inline Geometry geometryOf(const Mesh& mesh) {
  GeometryResult g = computeGeometry(mesh);
  EXPECT_TRUE(g.status.ok()) << g.status.message;
  return g.geometry;
}

// Gauss–Newton with its line search never increases the energy (issue 4's invariant).
inline void expectNonIncreasing(const std::vector<double>& history) {
  ASSERT_FALSE(history.empty());
  for (size_t i = 1; i < history.size(); ++i) EXPECT_LE(history[i], history[i - 1]) << "energy rose at iteration " << i;
}

}  // namespace mf::test
