// Solver faults (issue 8): singular systems fixed by a documented gauge, non-convergence reported
// with the best iterate kept, and degenerate-looking faces that never give NaN frames.
//
// The gauges under test (core/field/solve_field.h, core/metric/optimize_metric.h):
//  * field: a component without constraints takes its own smoothest field (the eigenvector of the
//    smallest eigenvalue; its global rotation is the eigenvector's phase, fixed by the solver's
//    deterministic start), never the zero field; components never influence each other.
//  * metric: τ Σ_t |t| ‖𝔤_t‖² with τ = kGaugeWeight picks, among metrics of equal energy, the one
//    closest to the reference ḡ (𝔤 = 0): a component without metric constraints keeps 𝔤 = 0, and
//    the conformal factor that scale-free constraints (angles) leave open stays at the reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/mesh/mesh_topology.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "core/pipeline/run_pipeline.h"
#include "field/field_test_meshes.h"
#include "pipeline/pipeline_test_meshes.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::loadExample;

Mesh loadText(const std::string& text, const std::string& name) {
  LoadMeshResult r = loadMeshFromBuffer(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), name);
  EXPECT_TRUE(r.status.ok()) << name << ": " << r.status.message;
  return r.mesh;
}

std::string num(double x) {
  std::ostringstream o;
  o.precision(17);
  o << x;
  return o.str();
}

// `a` followed by `b` shifted by `offset` (two components; b's faces come after a's).
Mesh disjointUnion(const Mesh& a, const Mesh& b, const Vec3& offset) {
  Mesh m = a;
  std::vector<Mesh::VertexHandle> v;
  for (auto vh : b.vertices()) {
    const auto p = b.point(vh);
    v.push_back(m.add_vertex(Mesh::Point(p[0] + offset.x(), p[1] + offset.y(), p[2] + offset.z())));
  }
  for (auto fh : b.faces()) {
    std::vector<Mesh::VertexHandle> f;
    for (auto vh : b.fv_range(fh)) f.push_back(v[vh.idx()]);
    m.add_face(f);
  }
  return m;
}

// Every frame vector, angle and metric entry of a pipeline result is finite; the Euclidean-unit
// check applies when the metric stage did not run.
void expectFiniteField(const Mesh& mesh, const PipelineResult& r) {
  ASSERT_TRUE(r.hasField);
  ASSERT_EQ(r.field.angle.size(), mesh.n_faces());
  for (std::size_t t = 0; t < mesh.n_faces(); ++t) {
    ASSERT_TRUE(std::isfinite(r.field.angle[t])) << "face " << t;
    ASSERT_TRUE(r.field.frame[t][0].allFinite() && r.field.frame[t][1].allFinite()) << "face " << t;
    ASSERT_GT(r.field.frame[t][0].norm(), 0) << "face " << t;
    ASSERT_TRUE(r.metric.logG[t].allFinite()) << "face " << t;
  }
  const nlohmann::json j = fieldToJson(mesh, r);
  for (const auto& face : j["vectors"])
    for (const auto& v : face)
      for (const auto& x : v) ASSERT_TRUE(x.is_number() && std::isfinite(x.get<double>())) << x;
}

// ---------------------------------------------------------------- singular systems: gauges

// A closed mesh without any constraint: the field system A z = 0 has only the trivial solution,
// so the smoothest unit field is the eigenvector; it exists, is finite and unit everywhere, and
// its indices sum to N·χ. The gauge is deterministic: the same input gives the same field.
TEST(SolverFaults, ClosedMeshWithoutConstraintsGetsTheSmoothestField) {
  for (const std::string name : {"cube.obj", "spot.obj"}) {
    SCOPED_TRACE(name);
    Mesh mesh = loadExample(name);
    PipelineResult r = runPipeline(mesh, Design{}, PipelineOptions{});
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    expectFiniteField(mesh, r);
    EXPECT_EQ(r.field.indexSum, 4 * test::eulerCharacteristic(mesh));
    EXPECT_GT(r.report["field"]["eigen_iterations"].get<int>(), 0) << "the unconstrained (eigen) path ran";
    // Euclidean frames are orthonormal (DESIGN.md: F_tᵀ g F_t = I with g = I), to rounding.
    for (std::size_t t = 0; t < mesh.n_faces(); ++t) {
      const auto& F = r.field.frame[t];
      ASSERT_NEAR(F[0].norm(), 1, 1e-12);
      ASSERT_NEAR(F[0].dot(F[1]), 0, 1e-12);
    }
    PipelineResult again = runPipeline(mesh, Design{}, PipelineOptions{});
    ASSERT_TRUE(again.status.ok());
    for (std::size_t t = 0; t < mesh.n_faces(); ++t) ASSERT_EQ(again.field.angle[t], r.field.angle[t]) << "face " << t;
  }
}

// Two components, a direction on the first only: the second gets its own smoothest field (never
// the zero field, never NaN), and neither influences the other. The constrained one is a linear
// solve of its own block (the system is block diagonal), so its angles equal those of the same
// component solved alone, to rounding (1e-9 rad). The free one is the smallest eigenvector of its
// block whatever the start vector (shift-invert Lanczos, stopped at a relative Ritz residual of
// FieldOptions::eigen_tolerance = 1e-7, whose Rayleigh quotient is then exact to ~τ²), so the
// energies add: E(union) = E(first alone) + E(second alone) — checked to 1e-6 relative. The free
// component is the cube; the test checks the eigen solve converged before its cap. The sphere is
// also solved free beside a constrained component, for finiteness and the index sum.
TEST(SolverFaults, UnconstrainedComponentGetsItsOwnGauge) {
  const Mesh a = loadExample("bob_small.obj"), b = loadExample("cube.obj");
  const Mesh both = disjointUnion(a, b, Vec3(5, 0, 0));
  ASSERT_EQ(meshTopology(both).components, 2u);
  const int Fa = int(a.n_faces());
  Design d;
  DirectionPrimitive p;
  p.face = 3;
  p.direction = computeGeometry(a).geometry.e1[3];
  d.directions.push_back(p);

  PipelineResult r = runPipeline(both, d, PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  expectFiniteField(both, r);
  EXPECT_EQ(r.field.indexSum, 4 * test::eulerCharacteristic(both));
  PipelineResult ra = runPipeline(a, d, PipelineOptions{});
  PipelineResult rb = runPipeline(b, Design{}, PipelineOptions{});
  ASSERT_TRUE(ra.status.ok() && rb.status.ok());
  for (int t = 0; t < Fa; ++t) ASSERT_NEAR(r.field.angle[t], ra.field.angle[t], 1e-9) << "face " << t;
  ASSERT_LT(rb.report["field"]["eigen_iterations"].get<int>(), FieldOptions{}.max_eigen_iterations);
  ASSERT_LT(r.report["field"]["eigen_iterations"].get<int>(), FieldOptions{}.max_eigen_iterations);
  const double Eab = r.report["field"]["energy"].get<double>();
  const double Ea = ra.report["field"]["energy"].get<double>(), Eb = rb.report["field"]["energy"].get<double>();
  EXPECT_NEAR(Eab, Ea + Eb, 1e-6 * (Ea + Eb));
  EXPECT_EQ(r.field.indexSum, ra.field.indexSum + rb.field.indexSum);

  const Mesh withSphere = disjointUnion(a, test::sphere(2), Vec3(5, 0, 0));
  PipelineResult rs = runPipeline(withSphere, d, PipelineOptions{});
  ASSERT_TRUE(rs.status.ok()) << rs.status.message;
  expectFiniteField(withSphere, rs);
  EXPECT_EQ(rs.field.indexSum, 4 * test::eulerCharacteristic(withSphere));
}

// The metric on the same two components, a uniform scale s on every face of the first: the
// second has no metric constraint, so its block of the normal equations has a zero right-hand side
// and the gauge keeps 𝔤 = 0 there (to rounding); the first meets 𝔤 = ln(I/s²) = −2 ln s·I up to
// the gauge's bias τ/w_s = 1e-10 (optimize_metric.h) — 1e-8 absolute leaves room for rounding.
TEST(SolverFaults, MetricOfAnUnconstrainedComponentStaysAtTheReference) {
  const Mesh a = test::sphere(2), b = loadExample("bob_small.obj");
  const Mesh both = disjointUnion(a, b, Vec3(5, 0, 0));
  const int Fa = int(a.n_faces());
  Design d;
  ScaleConstraint sc;
  sc.s = 2;
  for (int t = 0; t < Fa; ++t) sc.faces.push_back(t);
  d.scales.push_back(sc);
  PipelineResult r = runPipeline(both, d, PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_TRUE(r.report.contains("metric"));
  EXPECT_TRUE(r.report["metric"]["converged"].get<bool>());
  expectFiniteField(both, r);
  for (int t = 0; t < int(both.n_faces()); ++t) {
    if (t < Fa) {
      EXPECT_NEAR((r.metric.logG[t] + 2 * std::log(2.0) * Mat2::Identity()).norm(), 0, 1e-8) << "face " << t;
    } else {
      EXPECT_LT(r.metric.logG[t].norm(), 1e-12) << "face " << t;
    }
  }
  EXPECT_EQ(r.field.indexSum, 4 * test::eulerCharacteristic(both));
}

// Angle constraints alone are scale free (P_γ is invariant under g → c·g), so the conformal factor
// m = tr 𝔤 / 2 is a null direction of every term but the gauge, on a closed mesh as well. The
// gauge's gradient along it is 4τ Σ|t| m, zero at the start, so the iterates keep the reference
// size: the area-weighted mean of m stays within rounding of 0. Bound: a step moves the null mode by
// at most the rounding of Jᵀr over the LM damping (~1e-16 / 1e-8 relative, times 50 iterations);
// 1e-4 (a 0.01 % size change) is far above that and far below any size a design asks for.
TEST(SolverFaults, ScaleFreeConstraintsOnAClosedMeshKeepTheReferenceSize) {
  Mesh mesh = loadExample("spot.obj");
  GeometryResult g = computeGeometry(mesh);
  ASSERT_TRUE(g.status.ok());
  Design d;
  for (int t : {10, 1200, 2500, 4000, 5500}) {
    AnglePrimitive ap;
    ap.face = t;
    ap.d1 = g.geometry.e1[t];
    ap.d2 = std::cos(1.0) * g.geometry.e1[t] + std::sin(1.0) * g.geometry.e2[t];  // 57°: asks for a shear
    d.angles.push_back(ap);
  }
  PipelineResult r = runPipeline(mesh, d, PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  expectFiniteField(mesh, r);
  double sumAm = 0, sumA = 0;
  for (std::size_t t = 0; t < mesh.n_faces(); ++t) {
    sumAm += g.geometry.area[t] * 0.5 * r.metric.logG[t].trace();
    sumA += g.geometry.area[t];
  }
  EXPECT_LT(std::abs(sumAm / sumA), 1e-4);
  // and the constraints did act: the angles moved towards 90° in g (θ_δ below the Euclidean 33°)
  EXPECT_LT(r.report["metric"]["angle_deviation_deg"].get<double>(), 90 - 57.2957795 - 1);
}

// ---------------------------------------------------------------- non-convergence

// Gauss–Newton cut off after 2 iterations on a nonlinear design (single lengths and angles need
// many): NotConverged, with a message saying so, and the metric returned is the best iterate — the
// energy never rises (monotone line search), energy_final is the last and smallest of the history
// and equals the energy of the returned metric (checked by warm-starting from it: the restart's
// initial energy is that energy, to rounding: 1e-12 relative for a sum of ~10^3 squares).
TEST(SolverFaults, NonConvergenceIsReportedWithTheBestIterateKept) {
  Mesh mesh = loadExample("bob_small.obj");
  GeometryResult g = computeGeometry(mesh);
  ASSERT_TRUE(g.status.ok());
  Design d;
  for (int t = 0; t < int(mesh.n_faces()); t += 7) {
    DirectionPrimitive p;
    p.face = t;
    p.direction = g.geometry.e1[t];
    p.length = (t % 2) ? 0.05 : 0.4;  // alternating sizes: far from any smooth metric
    d.directions.push_back(p);
  }
  MetricConstraintsResult mc = buildMetricConstraints(mesh, g.geometry, d);
  ASSERT_TRUE(mc.status.ok()) << mc.status.message;
  MetricOptions o;
  o.max_iterations = 2;
  MetricResult m = optimizeMetric(mesh, g.geometry, mc.constraints, o);
  ASSERT_EQ(m.status.code, StatusCode::NotConverged) << m.status.message;
  EXPECT_FALSE(m.converged);
  EXPECT_NE(m.status.message.find("not converged"), std::string::npos) << m.status.message;
  ASSERT_EQ(m.metric.logG.size(), mesh.n_faces());
  for (const Mat2& L : m.metric.logG) ASSERT_TRUE(L.allFinite());
  ASSERT_GE(m.energy_history.size(), 2u);
  for (std::size_t i = 1; i < m.energy_history.size(); ++i) EXPECT_LE(m.energy_history[i], m.energy_history[i - 1]);
  EXPECT_LT(m.energy_final, m.energy_initial);
  EXPECT_EQ(m.energy_final, *std::min_element(m.energy_history.begin(), m.energy_history.end()));
  MetricOptions one = o;
  one.max_iterations = 1;
  MetricResult restart = optimizeMetric(mesh, g.geometry, mc.constraints, one, {}, &m.metric);
  ASSERT_FALSE(restart.energy_history.empty()) << restart.status.message;
  EXPECT_NEAR(restart.energy_history.front(), m.energy_final, 1e-12 * m.energy_final);
  EXPECT_LE(restart.energy_final, m.energy_final);
  // With the default budget the same design converges, to an energy no higher.
  MetricResult full = optimizeMetric(mesh, g.geometry, mc.constraints, MetricOptions{});
  EXPECT_TRUE(full.status.ok()) << full.status.message;
  EXPECT_LE(full.energy_final, m.energy_final);
}

// ---------------------------------------------------------------- degenerate-looking faces

// Valid meshes the loader keeps (area above kDegenerate threshold) that stress every division by
// an area, a length or a sine: a closed bipyramid of slivers (angles within 1e-4 of 0 and π), and a
// flat grid with one triangle squashed to area ~1e-9 of the cell. No design option may turn them
// into NaN frames: every stage either answers with finite numbers or refuses with a message.
TEST(SolverFaults, SliversNeverGiveNonFiniteFrames) {
  const double eps = 1e-4;
  const std::string bipyramid = "v 0 0 0\nv 1 0 0\nv 0.5 " + num(eps) + " 0\nv 0.5 " + num(eps / 3) +
                                " 0.5\nv 0.5 " + num(eps / 3) + " -0.5\nf 1 2 4\nf 2 3 4\nf 3 1 4\nf 2 1 5\nf 3 2 5\nf 1 3 5\n";
  std::string grid;
  const int n = 6;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      // (3, 3) moved to (3, 2 + δ): its two faces with (3, 2) become needles of area δ/2 and angle
      // ~δ; no face flips. δ = 1e-8: area 5e-9, above the loader's 1e-12·diag² = 7.2e-11.
      const double y = (i == 3 && j == 3) ? 2 + 1e-8 : j;
      grid += "v " + num(i) + " " + num(y) + " 0\n";
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 2, e = a + n + 1;
      grid += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + "\n";
      grid += "f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(e) + "\n";
    }
  struct Case { std::string name; Mesh mesh; };
  std::vector<Case> cases = {{"bipyramid.obj", loadText(bipyramid, "bipyramid.obj")}};
  LoadMeshResult gr = loadMeshFromBuffer(reinterpret_cast<const std::uint8_t*>(grid.data()), grid.size(), "grid.obj");
  ASSERT_TRUE(gr.status.ok()) << gr.status.message;
  cases.push_back({"squashed_grid.obj", gr.mesh});
  for (const Case& c : cases) {
    ASSERT_GT(c.mesh.n_faces(), 0u) << c.name;
    for (int variant = 0; variant < 4; ++variant) {
      SCOPED_TRACE(c.name + " variant " + std::to_string(variant));
      Design d;
      if (variant == 1) d.autos.curvature = true;
      if (variant == 2) d.autos.features = d.autos.boundary = d.autos.feature_sizing = true;
      if (variant == 3) {
        d.params.symmetry = 6;
        ScaleConstraint sc;
        sc.faces = {0};
        sc.s = 0.5;
        d.scales.push_back(sc);
      }
      PipelineResult r = runPipeline(c.mesh, d, PipelineOptions{});
      if (variant == 0) ASSERT_TRUE(r.status.ok()) << "the plain field always solves: " << r.status.message;
      if (!r.status.ok()) {
        // A refusal is an answer too, if it says why in one line (never an internal error).
        EXPECT_EQ(r.status.code, StatusCode::InvalidInput) << r.status.message;
        EXPECT_FALSE(r.status.message.empty());
        continue;
      }
      expectFiniteField(c.mesh, r);
      EXPECT_EQ(r.field.indexSum, long(d.params.symmetry) * test::eulerCharacteristic(c.mesh));
    }
  }
}

}  // namespace
}  // namespace mf
