// Poincaré–Hopf in the g-connection of the automatic principal-curvature metric (paper Sec. 4.2,
// 4.3; DESIGN.md invariants), on every test mesh, N ∈ {4, 6}, with the curvature directions fed to
// the field (designFieldConstraints). Also prints how well the field follows the principal
// directions with and without those alignment constraints (the metric alone).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "core/connection/metric_connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/mesh/mesh_topology.h"
#include "core/metric/metric.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "core/pipeline/design_field_constraints.h"
#include "test_meshes.h"

namespace mf {
namespace {

// Weighted mean over the curvature constraints of the g-angle between the constrained direction and
// the field's nearest vector (rad).
double meanAlignment(const FieldConstraintsResult& fc, const Connection& c, const FrameField& f, int N) {
  double num = 0, den = 0;
  for (const DirectionConstraint& k : fc.constraints) {
    const Vec2 u = c.toBasis[k.face] * k.direction;
    num += k.weight * std::abs(wrapAngle(N * (f.angle[k.face] - std::atan2(u.y(), u.x())))) / N;
    den += k.weight;
  }
  return den > 0 ? num / den : 0;
}

TEST(GConnectionField, PoincareHopfWithTheCurvatureMetricOnEveryMesh) {
  for (const std::string& path : test::testMeshes(test::MeshSet::Small)) {
    SCOPED_TRACE(path);
    LoadMeshResult lm = loadMeshFromFile(path);
    ASSERT_TRUE(lm.status.ok()) << lm.status.message;
    const Mesh& mesh = lm.mesh;
    GeometryResult gr = computeGeometry(mesh);
    ASSERT_TRUE(gr.status.ok()) << gr.status.message;
    const Geometry& geo = gr.geometry;
    Design design;
    design.autos.curvature = true;
    MetricConstraintsResult mc = buildMetricConstraints(mesh, geo, design);
    ASSERT_TRUE(mc.status.ok()) << mc.status.message;
    MetricResult metric = optimizeMetric(mesh, geo, mc.constraints);
    ASSERT_TRUE(metric.status.ok() || metric.status.code == StatusCode::NotConverged) << metric.status.message;
    ConnectionResult conn = metricConnection(mesh, geo, metric.metric);
    ASSERT_TRUE(conn.status.ok()) << conn.status.message;
    const long chi = meshTopology(mesh).euler_characteristic;
    for (int N : {4, 6}) {
      SCOPED_TRACE(N);
      design.params.symmetry = N;
      FieldConstraintsResult fc = designFieldConstraints(mesh, geo, design);
      ASSERT_TRUE(fc.status.ok()) << fc.status.message;
      FieldOptions fo;
      fo.symmetry = N;
      FieldResult f = solveField(mesh, geo, conn.connection, fc.constraints, fo);
      ASSERT_TRUE(f.status.ok()) << f.status.message;
      // Poincaré–Hopf: Σ index = N χ exactly (integers), and the singularity list carries it all.
      EXPECT_EQ(f.field.indexSum, N * chi);
      long listed = 0;
      for (const Singularity& s : f.field.singularities) listed += s.index;
      EXPECT_EQ(listed, N * chi);
      // Every frame is g-orthonormal for N = 4 (columns 2π/4 apart in B_t): F_tᵀ g_t F_t = I.
      if (N == 4) {
        double worst = 0;
        for (std::size_t t = 0; t < mesh.n_faces(); ++t) {
          Mat2 F;
          F << f.field.frame[t][0], f.field.frame[t][1];
          worst = std::max(worst, (F.transpose() * expSym(metric.metric.logG[t]) * F - Mat2::Identity()).cwiseAbs().maxCoeff());
        }
        EXPECT_LT(worst, 1e-9);
      }
      const double aligned = meanAlignment(fc, conn.connection, f.field, N);
      double metricOnly = std::nan("");  // measured for N = 4 only (test time)
      if (N == 4) {  // the same field without the curvature directions (the state before they were fed)
        FieldResult g = solveField(mesh, geo, conn.connection, {}, fo);
        ASSERT_TRUE(g.status.ok()) << g.status.message;
        metricOnly = meanAlignment(fc, conn.connection, g.field, N);
        // The constrained field minimises smoothness + w_a·misalignment; the unconstrained one only
        // smoothness, so it cannot be better aligned (up to the N-RoSy averaging of the two terms).
        EXPECT_LE(aligned, metricOnly + 1e-9);
      }
      std::printf("[PH g-connection] %-28s N=%d  faces %6zu  chi %3ld  singularities %5zu  curvature constraints %6d  "
                  "mean alignment to principal dirs %.2f deg (metric only %.2f deg)  guarded faces %ld  max correction %.3g rad\n",
                  path.substr(path.find_last_of('/') + 1).c_str(), N, mesh.n_faces(), chi, f.field.singularities.size(),
                  fc.curvatureConstraints, aligned * 180 / kPi, metricOnly * 180 / kPi, conn.guardedFaces,
                  conn.maxCorrection);
    }
  }
}

}  // namespace
}  // namespace mf
