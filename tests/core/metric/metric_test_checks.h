// Set-up and checks the metric suites share.
#pragma once
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/design/design.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/mesh/mesh.h"
#include "core/metric/metric_constraints.h"
#include "test_meshes.h"

namespace mf::test {

// The mesh's Euclidean geometry; a failure fails the calling test.
inline Geometry geometryOf(const Mesh& mesh) {
  GeometryResult g = computeGeometry(mesh);
  EXPECT_TRUE(g.status.ok()) << g.status.message;
  return g.geometry;
}

// An example mesh (examples/meshes/<file>), its geometry and the metric constraints of a design; a
// failure fails the calling test.
struct DesignedMesh {
  Mesh mesh;
  Geometry geo;
  MetricConstraints mc;
};
inline DesignedMesh designedExample(const std::string& file, const Design& design,
                                    const MetricConstraintOptions& options = {}) {
  DesignedMesh s;
  LoadMeshResult lm = loadMeshFromFile(examplesDir() + "/" + file);
  EXPECT_TRUE(lm.status.ok()) << file << ": " << lm.status.message;
  s.mesh = lm.mesh;
  s.geo = geometryOf(s.mesh);
  const MetricConstraintsResult cr = buildMetricConstraints(s.mesh, s.geo, design, options);
  EXPECT_TRUE(cr.status.ok()) << cr.status.message;
  s.mc = cr.constraints;
  return s;
}

// Gauss–Newton with its line search never increases the energy (issue 4's invariant).
inline void expectNonIncreasing(const std::vector<double>& history) {
  ASSERT_FALSE(history.empty());
  for (size_t i = 1; i < history.size(); ++i) EXPECT_LE(history[i], history[i - 1]) << "energy rose at iteration " << i;
}

}  // namespace mf::test
