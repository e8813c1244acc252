// runPipeline and fieldToJson: report keys, cancel, design constraints reaching the field,
// bad designs refused, the field file's shape.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/pipeline/design_field_constraints.h"
#include "core/pipeline/run_pipeline.h"
#include "field/field_test_meshes.h"
#include "metric/metric_test_meshes.h"
#include "pipeline/pipeline_test_meshes.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::loadExample;

TEST(RunPipeline, ReportHasTheDesignKeys) {
  for (const std::string name : {"spot.obj", "bob_small.obj", "cube.obj"}) {
    SCOPED_TRACE(name);
    Mesh mesh = loadExample(name);
    PipelineResult r = runPipeline(mesh, Design{}, PipelineOptions{});
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    const auto& rep = r.report;
    for (const char* k : {"faces", "vertices", "boundary_loops", "components", "euler_characteristic"})
      EXPECT_TRUE(rep["mesh"].contains(k)) << k;
    for (const char* k : {"constraints", "connection", "field", "total"}) EXPECT_TRUE(rep["timings_s"].contains(k)) << k;
    for (const char* k : {"symmetry", "singularities", "index_sum"}) EXPECT_TRUE(rep["field"].contains(k)) << k;
    EXPECT_FALSE(rep.contains("metric"));  // missing stages are absent, not zero
    EXPECT_FALSE(rep.contains("quads"));
    const long chi = test::eulerCharacteristic(mesh);
    EXPECT_EQ(rep["mesh"]["faces"].get<long>(), long(mesh.n_faces()));
    EXPECT_EQ(rep["mesh"]["euler_characteristic"].get<long>(), chi);
    EXPECT_EQ(rep["field"]["symmetry"].get<int>(), 4);
    EXPECT_EQ(rep["field"]["index_sum"].get<double>(), double(chi));
    EXPECT_EQ(rep["field"]["singularities"].get<std::size_t>(), r.field.singularities.size());
    EXPECT_TRUE(r.hasField);
    EXPECT_GE(rep["timings_s"]["total"].get<double>(), rep["timings_s"]["field"].get<double>());
  }
}

// Cancel at each stage: the first call of a stage returns Cancel → Status Cancelled, no field.
TEST(RunPipeline, CancelAtEveryStage) {
  Mesh mesh = loadExample("bob_small.obj");
  for (const std::string stage : {"constraints", "connection", "field"}) {
    SCOPED_TRACE(stage);
    bool cancelled = false;
    ProgressCallback cb = [&](const Progress& p) {
      if (p.stage == stage) {
        cancelled = true;
        return ProgressAction::Cancel;
      }
      return ProgressAction::Continue;
    };
    PipelineResult r = runPipeline(mesh, Design{}, PipelineOptions{}, cb);
    EXPECT_TRUE(cancelled);
    EXPECT_EQ(r.status.code, StatusCode::Cancelled);
    EXPECT_FALSE(r.hasField);
    EXPECT_TRUE(r.report.is_object());
    EXPECT_FALSE(r.report.contains("field"));
  }
}

// A design direction (a 3D world vector with a component along the normal) is met by the field's
// nearest vector: with w_a = 1e8 the optimality bound of solve_field_test (2 Σ w_e / w_a / N·1.6) is
// ~1e-7 rad; 1e-5 leaves room for the face's edge weights.
TEST(RunPipeline, DesignDirectionsReachTheField) {
  Mesh mesh = loadExample("spot.obj");
  GeometryResult g = computeGeometry(mesh);
  ASSERT_TRUE(g.status.ok());
  Design d;
  d.params.w_a = 1e8;
  for (int face : {10, 2000, 5000}) {
    DirectionPrimitive p;
    p.face = face;
    p.direction = g.geometry.e1[face] * std::cos(0.3 * face) + g.geometry.e2[face] * std::sin(0.3 * face) +
                  0.5 * g.geometry.normal[face];
    d.directions.push_back(p);
  }
  PipelineResult r = runPipeline(mesh, d, PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  for (const auto& p : d.directions) {
    const int t = p.face;
    const Vec3 inPlane = p.direction - p.direction.dot(r.geometry.normal[t]) * r.geometry.normal[t];
    const Vec2 f = r.field.frame[t][0];
    const Vec3 v = f.x() * r.geometry.e1[t] + f.y() * r.geometry.e2[t];
    const double angle = std::atan2(v.cross(inPlane).dot(r.geometry.normal[t]), v.dot(inPlane));
    EXPECT_LT(std::abs(wrapAngle(4 * angle)) / 4, 1e-5) << "face " << t;
  }
  EXPECT_LT(r.report["field"]["alignment_error_max_deg"].get<double>(), 1e-5 * 180 / kPi);
}

// autos.features on the cube: a cross aligned with the 12 sharp edges exists with zero energy, so
// the field is feature aligned to rounding and its only singularities are the 8 corners, each
// with index N·(π/2)/(2π) = 1 (angle defect π/2).
TEST(RunPipeline, CubeFeatureAlignedFieldHasEightCornerSingularities) {
  Mesh mesh = loadExample("cube.obj");
  Design d;
  d.autos.features = true;
  PipelineResult r = runPipeline(mesh, d, PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_GT(r.report["field"]["constraints"].get<int>(), 0);
  EXPECT_LT(r.report["field"]["alignment_error_max_deg"].get<double>(), 1e-6);
  EXPECT_LT(r.report["field"]["energy"].get<double>(), 1e-9);
  ASSERT_EQ(r.field.singularities.size(), 8u);
  for (const auto& s : r.field.singularities) {
    EXPECT_EQ(s.index, 1);
    EXPECT_NEAR(r.geometry.angleDefect[s.vertex], kPi / 2, 1e-9);
  }
}

// The report's curve coverage (quads.curve_*): the cube's 12 feature edges all on quad edges, and the
// report's numbers are the result's measure.
TEST(RunPipeline, CubeQuadsHaveEveryFeatureOnQuadEdges) {
  Mesh mesh = loadExample("cube.obj");
  Design d;
  d.autos.features = true;
  PipelineOptions o;
  o.quads = true;
  PipelineResult r = runPipeline(mesh, d, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& q = r.report["quads"];
  EXPECT_EQ(q["curves"].get<std::size_t>(), 12u);
  EXPECT_EQ(q["curve_gaps"].get<std::size_t>(), 0u);
  EXPECT_EQ(q["curves_with_gaps"].get<std::size_t>(), 0u);
  EXPECT_EQ(q["curve_gap_edges"].get<std::size_t>(), 0u);
  EXPECT_EQ(q["curve_gap_length_pct"].get<double>(), 0.0);
  EXPECT_TRUE(q["curve_gap_faces"].empty());
  EXPECT_EQ(q["curves"].get<std::size_t>(), r.quads.curves.curves);
}

// Quads of --auto curvature,features,boundary at about targetQuads quads (0: the default density),
// snapped onto the curves or not (snap_to_curves.h).
PipelineResult quadsOfTheAutomaticDesign(const Mesh& mesh, long targetQuads = 0, bool snapToCurves = true) {
  Design d;
  d.autos.curvature = d.autos.features = d.autos.boundary = true;
  if (targetQuads > 0) d.params.target_quads = targetQuads;
  PipelineOptions o;
  o.quads = true;
  o.extraction.snap_to_curves = snapToCurves;
  return runPipeline(mesh, d, o);
}

// Two 30° pages hinged at a crease, the automatic design (corner sectors, metric_constraints.h): the
// apex where the crease and both sides meet is a quad vertex and every curve is on quad edges.
// Without the sectors' angle constraints the field turns no quarter turn across either page there
// and the tip is cut off (1 gap, 11 quads repaired).
TEST(RunPipeline, AnAcuteCornerOfThreeCurvesIsAQuadVertex) {
  PipelineResult r = quadsOfTheAutomaticDesign(test::makeBook(16, 30), 200);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& q = r.report["quads"];
  EXPECT_TRUE(q["pure_quad"].get<bool>());
  EXPECT_EQ(q["curves"].get<std::size_t>(), 5u);
  EXPECT_EQ(q["curve_gaps"].get<std::size_t>(), 0u);
  bool apex = false;
  for (const Vec3& p : r.quads.quads.positions) apex = apex || p.norm() < 1e-9;
  EXPECT_TRUE(apex);
}

// bob_small's tail tip, three creases with sectors of 36°, 42° and 116°: at 1,000 quads every feature
// curve is on quad edges (without the corner sectors four stretches over five edges are not).
TEST(RunPipeline, BobSmallKeepsEveryCreaseAtAThousandQuads) {
  PipelineResult r = quadsOfTheAutomaticDesign(loadExample("bob_small.obj"), 1000);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& q = r.report["quads"];
  EXPECT_TRUE(q["pure_quad"].get<bool>());
  EXPECT_GT(q["curves"].get<std::size_t>(), 10u);
  EXPECT_EQ(q["curve_gaps"].get<std::size_t>(), 0u);
}

// Snapping the quads back onto the feature curves (snap_to_curves.h), on the automatic design at
// the default density: bob_small and spot (shipped: 11 and 2 stretches snapped, spot's two creases
// then wholly on quad edges) and, in the extended suite, cat_head (two). The same quads (only
// vertices move), fewer curve gap edges, and no quad below the snap's Jacobian bound that was not
// there before.
TEST(RunPipeline, SnappingBringsQuadsBackOntoCurvesAndKeepsTheMeshValid) {
  std::vector<std::pair<std::string, Mesh>> meshes{{"bob_small", loadExample("bob_small.obj")}, {"spot", loadExample("spot.obj")}};
  if (test::hasSharedMeshes())
    for (const std::string file : {"cat_head.obj", "camelhead.off"}) {
      auto loaded = loadMeshFromFile(test::sharedMeshesDir() + "/" + file);
      ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
      meshes.emplace_back(file.substr(0, file.find('.')), loaded.mesh);
    }
  for (const auto& [name, mesh] : meshes) {
    SCOPED_TRACE(name);
    PipelineResult snapped = quadsOfTheAutomaticDesign(mesh);
    PipelineResult raw = quadsOfTheAutomaticDesign(mesh, 0, /*snapToCurves=*/false);
    ASSERT_TRUE(snapped.status.ok() && raw.status.ok());
    const auto &qs = snapped.report["quads"], &qr = raw.report["quads"];
    EXPECT_GT(qs["curve_snapped_stretches"].get<std::size_t>(), 0u);
    EXPECT_EQ(qr["curve_snapped_stretches"].get<std::size_t>(), 0u);
    EXPECT_EQ(snapped.quads.quads.quads, raw.quads.quads.quads);
    EXPECT_LT(qs["curve_gap_edges"].get<std::size_t>(), qr["curve_gap_edges"].get<std::size_t>());
    EXPECT_LT(qs["curve_gaps"].get<std::size_t>(), qr["curve_gaps"].get<std::size_t>());
    EXPECT_TRUE(qs["pure_quad"].get<bool>() && qs["manifold"].get<bool>());
    EXPECT_GE(qs["min_scaled_jacobian"].get<double>(),
              std::min(SnapToCurvesOptions{}.min_scaled_jacobian, qr["min_scaled_jacobian"].get<double>()));
    // Every curve on quad edges: spot's, and camelhead's (its mouth one crease of the twin rule,
    // feature_curves.h; a neck corner the quads cut across slid onto).
    if (name == "spot" || name == "camelhead") EXPECT_EQ(qs["curve_gaps"].get<std::size_t>(), 0u);
  }
}

// autos.boundary on a flat square: boundary aligned, the four corners carry the index, Σ = χ = 1.
TEST(RunPipeline, BoundaryAlignmentOnAFlatSquare) {
  Mesh mesh = test::flatSquare(10);
  Design d;
  d.autos.boundary = true;
  PipelineResult r = runPipeline(mesh, d, PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.report["field"]["index_sum"].get<double>(), 1.0);
  EXPECT_EQ(r.report["field"]["singularities"].get<int>(), 4);
  EXPECT_EQ(r.report["field"]["boundary_singularities"].get<int>(), 4);
  EXPECT_EQ(r.report["mesh"]["boundary_loops"].get<int>(), 1);
}

// Issue 6's command (--auto curvature,features,boundary --quads) on hele_shaw, a planar disk whose
// fingers and necks are a few grid cells wide: the output is the field-aligned grid over the disk
// with small local repairs, never the whole disk split triangle by triangle (before: a hole across
// a neck removed the finger beyond it as an "island", the holes grew over 96 % of the area and the
// disk was remeshed; with 1.5× density retries a 112-edge hole was left open). The extended suite;
// without ../shared/meshes the flat square stands in (same assertions).
TEST(RunPipeline, NarrowFingersGiveTheGridWithLocalRepairs) {
  Mesh mesh;
  std::string name = "flat square";
  if (test::hasSharedMeshes()) {
    auto loaded = loadMeshFromFile(test::sharedMeshesDir() + "/hele_shaw.obj");
    ASSERT_TRUE(loaded.status.ok()) << loaded.status.message;
    mesh = loaded.mesh;
    name = "hele_shaw";
  } else {
    mesh = test::flatSquare(10);
  }
  SCOPED_TRACE(name);
  PipelineResult r = quadsOfTheAutomaticDesign(mesh);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& q = r.report["quads"];
  EXPECT_TRUE(q["pure_quad"].get<bool>());
  EXPECT_TRUE(q["manifold"].get<bool>());
  EXPECT_TRUE(q["problems"].empty()) << q["problems"].dump();
  // Repairs local: no region over 10 % of the faces (web/src/quad_status.js: 'coarse' above that).
  for (const auto& p : q["repairs"]) {
    EXPECT_NE(p["kind"].get<std::string>(), "remeshed_component") << p["message"].get<std::string>();
    EXPECT_LT(p["count"].get<double>(), 0.1 * mesh.n_faces()) << p["message"].get<std::string>();
  }
  // The grid's quads outnumber the patches' by far.
  EXPECT_LT(q["repaired_quads"].get<double>(), 0.25 * q["count"].get<double>());
  // The boundary on quad edges, the fingers' tips too (their corners, a cell or less apart, slid onto).
  EXPECT_EQ(q["curve_gaps"].get<std::size_t>(), 0u) << q["curve_gap_polylines"].dump();
}

// A repair patch over more than 10 % of the faces (web/src/quad_status.js calls it 'coarse') is
// not accepted while a finer grid may be tried: quadrangulate retries at twice the density. On
// bob_small (shipped) with the design the default grid (100 quads) leaves a patch of 237 of
// 500 faces (Hausdorff 0.13 of the diagonal); the retry at 200 quads has none over 50.
TEST(RunPipeline, ACoarseRepairPatchIsRetriedOnAFinerGrid) {
  Mesh mesh = loadExample("bob_small.obj");
  PipelineResult r = quadsOfTheAutomaticDesign(mesh);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& q = r.report["quads"];
  EXPECT_TRUE(q["pure_quad"].get<bool>() && q["manifold"].get<bool>() && q["closed"].get<bool>());
  EXPECT_TRUE(q["problems"].empty()) << q["problems"].dump();
  const bool retriesLeft = q["density_retries"].get<int>() < 3 && !q["work_capped"].get<bool>();
  for (const auto& p : q["repairs"])
    if (retriesLeft) EXPECT_LE(p["count"].get<double>(), 0.1 * mesh.n_faces()) << p["message"].get<std::string>();
  EXPECT_GE(q["density_retries"].get<int>(), 1);  // the default grid's patch was coarse
  EXPECT_LT(q["hausdorff_rel"].get<double>(), 0.1);
}

TEST(RunPipeline, BadDesignIsRefusedNamingTheField) {
  Mesh mesh = loadExample("cube.obj");
  Design d;
  DirectionPrimitive p;
  p.face = 4800;
  d.directions.push_back(p);
  PipelineResult r = runPipeline(mesh, d, PipelineOptions{});
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("directions[0].face"), std::string::npos) << r.status.message;

  // A direction along the face normal has no in-plane part.
  GeometryResult g = computeGeometry(mesh);
  d.directions[0].face = 3;
  d.directions[0].direction = g.geometry.normal[3];
  r = runPipeline(mesh, d, PipelineOptions{});
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("normal"), std::string::npos) << r.status.message;

  Design s;
  s.params.symmetry = 0;
  r = runPipeline(mesh, s, PipelineOptions{});
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
}

// fieldToJson: N unit tangent world vectors per face (Euclidean metric: lengths 1, logG 0), with
// consecutive vectors 2π/N apart; singularities with positions; index_sum = χ.
TEST(FieldToJson, ShapeAndTangency) {
  Mesh mesh = loadExample("bob_small.obj");
  Design d;
  d.params.symmetry = 6;
  PipelineResult r = runPipeline(mesh, d, PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  nlohmann::json j = fieldToJson(mesh, r);
  EXPECT_EQ(j["format"], "metricframe-field");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["symmetry"], 6);
  const int F = int(mesh.n_faces());
  ASSERT_EQ(j["vectors"].size(), std::size_t(F));
  ASSERT_EQ(j["lengths"].size(), std::size_t(F));
  ASSERT_EQ(j["metric"].size(), std::size_t(F));
  for (int t = 0; t < F; ++t) {
    ASSERT_EQ(j["vectors"][t].size(), 6u);
    for (int k = 0; k < 6; ++k) {
      const auto& a = j["vectors"][t][k];
      const Vec3 v(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
      const auto& b = j["vectors"][t][(k + 1) % 6];
      const Vec3 w(b[0].get<double>(), b[1].get<double>(), b[2].get<double>());
      EXPECT_NEAR(v.norm(), 1, 1e-12);
      EXPECT_NEAR(j["lengths"][t][k].get<double>(), 1, 1e-12);
      EXPECT_NEAR(v.dot(r.geometry.normal[t]), 0, 1e-12);
      EXPECT_NEAR(v.dot(w), std::cos(2 * kPi / 6), 1e-12);
    }
    for (int k = 0; k < 3; ++k) EXPECT_EQ(j["metric"][t][k].get<double>(), 0);
  }
  EXPECT_EQ(j["singularities"].size(), r.field.singularities.size());
  for (const auto& s : j["singularities"]) EXPECT_EQ(s["position"].size(), 3u);
  EXPECT_EQ(j["index_sum"].get<double>(), double(test::eulerCharacteristic(mesh)));
}

}  // namespace
}  // namespace mf
