#include "core/pipeline/run_pipeline.h"

#include <cmath>
#include <exception>
#include <string>
#include <utility>

#include "core/common/timer.h"
#include "core/mesh/mesh_topology.h"
#include "core/connection/metric_connection.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "core/pipeline/design_field_constraints.h"
#include "core/pipeline/refined_design.h"
#include "core/pipeline/scan_denoising.h"
#include "core/geometry/smooth_mesh.h"
#include "core/quads/refine_for_parameterization.h"

namespace mf {

namespace {

nlohmann::json meshJson(const Mesh& mesh) {
  const MeshTopology topo = meshTopology(mesh);
  return {{"faces", topo.faces},
          {"vertices", topo.vertices},
          {"boundary_loops", topo.boundary_loops},
          {"components", topo.components},
          {"euler_characteristic", topo.euler_characteristic}};
}

// The connection the field is smooth in: the Levi-Civita connection of g when the metric stage ran,
// else the Euclidean one (g = ḡ). For the input mesh and for its refinement for the parameterization.
ConnectionResult fieldConnection(const Mesh& mesh, const Geometry& geometry, const Metric& metric, bool metricUsed) {
  if (metricUsed) return metricConnection(mesh, geometry, metric);
  ConnectionResult r;
  r.status = Status::success();
  r.connection = euclideanConnection(geometry);
  return r;
}

}  // namespace

PipelineResult runPipeline(const Mesh& mesh, const Design& design, const PipelineOptions& options,
                           const ProgressCallback& progress) {
  PipelineResult result;
  result.report = nlohmann::json::object();
  Timer total;
  nlohmann::json timings = nlohmann::json::object();
  auto finish = [&](Status status) {
    result.status = std::move(status);
    timings["total"] = total.seconds();
    result.report["timings_s"] = timings;
    return result;
  };
  try {
    result.report["mesh"] = meshJson(mesh);
    if (mesh.n_faces() == 0) return finish(Status::invalid("mesh has no faces"));

    // ------------------------------------------------------------ geometry + constraints
    if (reportProgress(progress, "constraints", 0, "geometry")) return finish(Status::cancelled());
    Timer tGeometry;
    GeometryOptions geometryOptions;
    geometryOptions.feature_angle_deg = design.params.feature_angle_deg;
    geometryOptions.feature_min_length_rel = design.params.feature_min_length_rel;
    geometryOptions.curvature_tensor = design.autos.curvature;   // 0.3–0.5 s on igea, read by nothing else
    geometryOptions.curvature_radius_rel = design.autos.curvature_radius_rel;
    GeometryResult geometry = computeGeometry(mesh, geometryOptions);
    timings["geometry"] = tGeometry.seconds();
    if (!geometry.status.ok()) return finish(geometry.status);
    result.geometry = std::move(geometry.geometry);

    if (reportProgress(progress, "constraints", 0.5, "field constraints")) return finish(Status::cancelled());
    Timer tConstraints;
    FieldConstraintsResult constraints = designFieldConstraints(mesh, result.geometry, design);
    timings["constraints"] = tConstraints.seconds();
    if (!constraints.status.ok()) return finish(constraints.status);

    // ------------------------------------------------------------ metric + connection
    // The metric stage runs when the design asks for any metric constraint (sizes, frames, angles,
    // curves, automatic curvature or sizing); otherwise g = ḡ and the report has no "metric" key.
    result.metric.logG.assign(mesh.n_faces(), Mat2::Zero());
    bool metricUsed = false;
    if (options.metric) {
      Timer tMetricConstraints;
      MetricConstraintsResult mc = buildMetricConstraints(mesh, result.geometry, design);
      timings["constraints"] = timings.value("constraints", 0.0) + tMetricConstraints.seconds();
      if (!mc.status.ok()) return finish(mc.status);
      const MetricConstraints& c = mc.constraints;
      if (!c.scales.empty() || !c.doubles.empty() || !c.lengths.empty() || !c.angles.empty() || !c.curves.empty()) {
        MetricResult metric = optimizeMetric(mesh, result.geometry, c, MetricOptions{}, progress,
                                             options.warmStart.logG.size() == mesh.n_faces() ? &options.warmStart : nullptr);
        timings["metric"] = metric.time_s;
        if (!metric.status.ok() && metric.status.code != StatusCode::NotConverged) return finish(metric.status);
        result.metric = std::move(metric.metric);
        result.report["metric"] = metricReportToJson(metric);
        result.faceSizeDeviationPct = std::move(metric.face_size_deviation_pct);
        result.faceAngleDeviationDeg = std::move(metric.face_angle_deviation_deg);
        metricUsed = true;
      }
    }
    if (reportProgress(progress, "connection", 0, metricUsed ? "Levi-Civita connection of g" : "Euclidean connection"))
      return finish(Status::cancelled());
    Timer tConnection;
    ConnectionResult connection = fieldConnection(mesh, result.geometry, result.metric, metricUsed);
    if (!connection.status.ok()) return finish(connection.status);
    result.connection = std::move(connection.connection);
    timings["connection"] = tConnection.seconds();

    // ------------------------------------------------------------ field
    FieldOptions fieldOptions;
    fieldOptions.symmetry = design.params.symmetry;
    fieldOptions.alignment_weight = design.params.w_a;
    fieldOptions.align_boundary = design.autos.boundary;
    FieldResult field = solveField(mesh, result.geometry, result.connection, constraints.constraints,
                                   fieldOptions, progress);
    timings["field"] = field.seconds;
    if (!field.status.ok()) return finish(field.status);
    result.field = std::move(field.field);
    result.hasField = true;
    int boundarySingularities = 0;
    for (const Singularity& s : result.field.singularities) boundarySingularities += s.boundary;
    result.report["field"] = {
        {"symmetry", result.field.symmetry},
        {"singularities", result.field.singularities.size()},
        {"boundary_singularities", boundarySingularities},
        {"index_sum", static_cast<double>(result.field.indexSum) / result.field.symmetry},
        {"constraints", field.constraints},
        {"energy", field.energy},
        {"eigen_iterations", field.iterations},
        {"alignment_error_max_deg", field.alignmentErrorMaxRad * 180 / kPi},
    };

    // ------------------------------------------------------------ scan denoising
    // (scan_denoising.h) The density the quads will ask for: the design's, else parameterize's default.
    const ScanDenoisingOptions& denoiseOptions = options.denoise;
    if (denoiseOptions.iterations > 0 && denoiseOptions.min_noise_turns_per_quad > 0) {
      Timer tDenoise;
      const ParameterizeOptions defaults;
      const long F = static_cast<long>(mesh.n_faces());
      const double quads =
          design.params.target_quads ? static_cast<double>(*design.params.target_quads)
          : design.params.quad_size  ? result.geometry.totalArea / (*design.params.quad_size * *design.params.quad_size)
                                     : static_cast<double>(std::max(defaults.default_min_quads,
                                                                    F / std::max<long>(1, defaults.default_faces_per_quad)));
      // The smoothing removes at most all of Σ|K|: below the gate with all of it (igea 0.009, skull
      // 0.017 quarter turns per quad), no smoothing is needed to know.
      double inputCurvature = 0;
      for (auto v : mesh.vertices())
        if (!mesh.is_boundary(v)) inputCurvature += std::abs(result.geometry.angleDefect[v.idx()]);
      const bool mayBeNoisy = inputCurvature / (kPi / 2) / quads > denoiseOptions.min_noise_turns_per_quad;
      const std::vector<Vec3> smoothedPositions =
          mayBeNoisy ? taubinSmoothedPositions(mesh, denoiseOptions.iterations) : std::vector<Vec3>{};
      const ScanNoise noise = mayBeNoisy ? measureScanNoise(mesh, result.geometry, smoothedPositions, quads) : ScanNoise{};
      if (mayBeNoisy && noise.turnsPerQuad > denoiseOptions.min_noise_turns_per_quad) {
        Mesh smoothed = mesh;
        for (auto v : smoothed.vertices()) {
          const Vec3& x = smoothedPositions[v.idx()];
          smoothed.set_point(v, Mesh::Point(x.x(), x.y(), x.z()));
        }
        PipelineOptions sub = options;
        sub.quads = false;
        sub.denoise.iterations = 0;
        PipelineResult s = runPipeline(smoothed, design, sub, progress);
        if (s.status.code == StatusCode::Cancelled) return finish(s.status);
        nlohmann::json denoise = {{"iterations", denoiseOptions.iterations},
                                  {"noise_turns_per_quad", noise.turnsPerQuad},
                                  {"singularities_input", result.field.singularities.size()},
                                  {"kept", false}};
        if (s.status.ok() && s.hasField) {
          TransferredField moved = transferFieldToInput(mesh, result.geometry, s.geometry, s.field, s.connection, s.metric);
          if (moved.status.ok() && moved.field.singularities.size() < result.field.singularities.size()) {
            result.field = std::move(moved.field);
            result.connection = std::move(moved.connection);
            if (metricUsed) result.metric = std::move(moved.metric);
            replaceFeatureCurves(result.geometry, s.geometry);
            if (s.report.contains("metric")) result.report["metric"] = s.report["metric"];
            nlohmann::json fieldReport = s.report["field"];
            int boundary = 0;
            for (const Singularity& sg : result.field.singularities) boundary += sg.boundary;
            fieldReport["singularities"] = result.field.singularities.size();
            fieldReport["boundary_singularities"] = boundary;
            fieldReport["index_sum"] = static_cast<double>(result.field.indexSum) / result.field.symmetry;
            result.report["field"] = fieldReport;
            denoise["kept"] = true;
          }
        }
        result.report["field"]["denoise"] = denoise;
      }
      timings["denoise"] = tDenoise.seconds();
    }

    // ------------------------------------------------------------ quads
    if (options.quads) {
      if (result.field.symmetry != 4)
        return finish(Status::invalid("quads need a 4-fold field (symmetry is " +
                                      std::to_string(result.field.symmetry) + ")"));
      ParameterizeOptions po;
      po.target_quads = design.params.target_quads;
      po.quad_size = design.params.quad_size;
      // Long edges against the grid cell (refine_for_parameterization.h): when the input mesh's own
      // result is not clean (a component remeshed, holes left open, or a patch over a tenth of the
      // faces) or needed a finer density than asked, the mesh is refined, the metric copied to the
      // children, the field constraints built again on the refined mesh (a design's own elements, which
      // name input faces, carried to the children: refined_design.h) and the field solved again there;
      // that result is kept only when it is better (quadOutcomeClass, then fewer density retries), its
      // face ids mapped back to the input's. A fallback, not the first try: a fan of 24 slivers, 400
      // quads asked, is clean unrefined at once and needed 3 retries and 458 repaired quads refined; a
      // fan of 160 is clean unrefined only after 2 retries (1,600 quads) and refined at once (400).
      const QuadSpacing spacing = quadSpacing(mesh, result.geometry, result.field, po, options.refine);
      if (spacing.stripSpacing > 0) po.quad_size = spacing.stripSpacing;
      result.quads = quadrangulate(mesh, result.geometry, result.field, po, progress, options.extraction);
      using Rank = std::pair<int, int>;  // (quadOutcomeClass, density retries): lower is better
      const Rank inputRank = result.quads.status.ok()
                                 ? Rank{quadOutcomeClass(result.quads, mesh.n_faces()), result.quads.densityRetries}
                                 : Rank{0, 0};
      if (spacing.refineEdge > 0 && inputRank > Rank{0, 0}) {
        Timer tRefine;
        GeometryOptions rgo = geometryOptions;
        RefinedForParameterization refined =
            refineForParameterization(mesh, result.geometry, result.field, spacing.refineEdge, rgo,
                                      options.refine.planar_delaunay);
        if (!refined.status.ok()) return finish(refined.status);
        // The metric copied to the children, the field solved again there (with the design's own
        // elements carried to the children: designOnRefinedMesh).
        const int rF = static_cast<int>(refined.mesh.n_faces());
        Metric m;
        m.logG.resize(rF);
        for (int t = 0; t < rF; ++t) {
          const Mat2 Q = childBasis(result.geometry, refined.parent[t], refined.geometry, t);
          m.logG[t] = Q.transpose() * result.metric.logG[refined.parent[t]] * Q;
        }
        ConnectionResult rc = fieldConnection(refined.mesh, refined.geometry, m, metricUsed);
        if (!rc.status.ok()) return finish(rc.status);
        const Design refinedDesign = designOnRefinedMesh(design, mesh, refined.mesh, refined.parent);
        FieldConstraintsResult rcon = designFieldConstraints(refined.mesh, refined.geometry, refinedDesign);
        if (!rcon.status.ok()) return finish(rcon.status);
        FieldResult rfield = solveField(refined.mesh, refined.geometry, rc.connection, rcon.constraints, fieldOptions, progress);
        if (!rfield.status.ok()) return finish(rfield.status);
        FrameField field = std::move(rfield.field);
        timings["refinement"] = tRefine.seconds();
        ParameterizeOptions rpo = po;
        rpo.target_quads.reset();
        rpo.quad_size = spacing.h;  // the input's density (the default counts input faces)
        QuadrangulateResult rq = quadrangulate(refined.mesh, refined.geometry, field, rpo, progress, options.extraction);
        if (rq.status.ok() && Rank{quadOutcomeClass(rq, refined.mesh.n_faces()), rq.densityRetries} < inputRank) {
          rq.parameterizationSeconds += result.quads.parameterizationSeconds;  // both attempts' work
          rq.extractionSeconds += result.quads.extractionSeconds;
          mapQuadsToInput(rq, refined.parent, std::make_shared<Mesh>(std::move(refined.mesh)));
          result.quads = std::move(rq);
        } else {
          result.quads.parameterizationSeconds += rq.parameterizationSeconds;
          result.quads.extractionSeconds += rq.extractionSeconds;
        }
      }
      result.quads.stripWidth = spacing.stripWidth;
      result.quads.stripSpacing = spacing.stripSpacing;
      timings["parameterization"] = result.quads.parameterizationSeconds;
      timings["quads"] = result.quads.extractionSeconds;
      if (!result.quads.status.ok()) return finish(result.quads.status);
      result.hasQuads = true;
      const QuadQuality& q = result.quads.quality;
      nlohmann::json problems = nlohmann::json::array();
      for (const QuadProblem& p : result.quads.problems)
        problems.push_back({{"kind", p.kind}, {"message", p.message}, {"count", p.count}, {"faces", p.faces}});
      nlohmann::json repairs = nlohmann::json::array();  // regions closed by a quad patch (not the grid there)
      for (const QuadProblem& p : result.quads.repairs)
        repairs.push_back({{"kind", p.kind}, {"message", p.message}, {"count", p.count}, {"faces", p.faces},
                           {"quads_filled", p.quadsFilled}, {"quads_removed", p.quadsRemoved}});
      nlohmann::json mapProblems = nlohmann::json::array();  // the grid's own problems the repair worked around
      for (const QuadProblem& p : result.quads.mapProblems)
        mapProblems.push_back({{"kind", p.kind}, {"message", p.message}, {"count", p.count}, {"faces", p.faces}});
      nlohmann::json gapPolylines = nlohmann::json::array();  // [[x, y, z, x, y, z, …], …]
      for (const auto& line : result.quads.curves.polylines) {
        nlohmann::json flat = nlohmann::json::array();
        for (const Vec3& p : line) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
        gapPolylines.push_back(std::move(flat));
      }
      result.report["quads"] = {
          {"count", q.count},
          {"pure_quad", q.pureQuad},
          {"manifold", q.manifold},
          {"closed", q.closed},
          {"boundary_edges", q.boundaryEdges},
          {"irregular_vertices", q.irregularVertices},
          {"angle_deviation_mean_deg", q.angleDeviationMeanDeg},
          {"min_scaled_jacobian", q.minScaledJacobian},
          {"hausdorff_rel", q.hausdorffRel},
          {"size_deviation_pct", q.sizeDeviationPct},
          {"grid_spacing", result.quads.gridSpacing},
          {"flipped_faces", result.quads.map.flippedFaces.size()},
          {"problems", problems},
          {"repaired_regions", q.repairedRegions},
          {"repaired_quads", q.repairedQuads},
          {"repairs", repairs},
          {"map_problems", mapProblems},
          {"density_retries", result.quads.densityRetries},
          {"dropped_iso_lines", result.quads.droppedIsoLines},
          {"curves", result.quads.curves.curves},
          {"curve_gaps", result.quads.curves.gaps},
          {"curves_with_gaps", result.quads.curves.curvesWithGaps},
          {"curve_gap_edges", result.quads.curves.gapEdges},
          {"curve_gap_edges_by_cause", {{"freed", result.quads.curves.gapEdgesFreed},
                                        {"dropped", result.quads.curves.gapEdgesDropped},
                                        {"repair", result.quads.curves.gapEdgesInRepairs},
                                        {"grid", result.quads.curves.gapEdgesOther}}},
          {"curve_gap_length_pct", result.quads.curves.gapLengthPct()},
          {"curve_gap_faces", result.quads.curves.faces},
          {"curve_gap_polylines", gapPolylines},
          {"curve_snapped_stretches", result.quads.snapped.stretches},
          {"curve_snapped_vertices", result.quads.snapped.vertices},
          {"work_capped", result.quads.workCapped},
          {"refined_faces", result.quads.refinedFaces},
          {"map_faces", result.quads.refinedMesh ? result.quads.refinedMesh->n_faces() : mesh.n_faces()},
          {"strip_width", result.quads.stripWidth},
          {"strip_spacing", result.quads.stripSpacing},
      };
    }
    return finish(Status::success());
  } catch (const std::bad_alloc&) {
    return finish(Status::invalid("out of memory (mesh too large)"));
  } catch (const std::exception& e) {
    return finish(Status::internal(std::string("pipeline: ") + e.what()));
  }
}

nlohmann::json fieldToJson(const Mesh& mesh, const PipelineResult& result) {
  nlohmann::json j = nlohmann::json::object();
  j["format"] = "metricframe-field";
  j["version"] = 1;
  if (!result.hasField) {
    j["faces"] = 0;
    return j;
  }
  const FrameField& field = result.field;
  const Geometry& g = result.geometry;
  const int F = static_cast<int>(mesh.n_faces());
  const int N = field.symmetry;
  j["symmetry"] = N;
  j["faces"] = F;
  nlohmann::json vectors = nlohmann::json::array(), lengths = nlohmann::json::array(),
                 metric = nlohmann::json::array();
  for (int t = 0; t < F; ++t) {
    const Mat2 Ginv = (t < static_cast<int>(result.connection.toBasis.size()))
                          ? Mat2(result.connection.toBasis[t].inverse())
                          : Mat2(Mat2::Identity());
    nlohmann::json vs = nlohmann::json::array(), ls = nlohmann::json::array();
    for (int k = 0; k < N; ++k) {
      const double a = field.angle[t] + 2 * kPi * k / N;
      const Vec2 d = Ginv * Vec2(std::cos(a), std::sin(a));
      const Vec3 w = d.x() * g.e1[t] + d.y() * g.e2[t];
      vs.push_back({w.x(), w.y(), w.z()});
      ls.push_back(w.norm());
    }
    vectors.push_back(std::move(vs));
    lengths.push_back(std::move(ls));
    const Mat2 L = t < static_cast<int>(result.metric.logG.size()) ? result.metric.logG[t] : Mat2(Mat2::Zero());
    metric.push_back({L(0, 0), 0.5 * (L(0, 1) + L(1, 0)), L(1, 1)});
  }
  j["vectors"] = std::move(vectors);
  j["lengths"] = std::move(lengths);
  j["metric"] = std::move(metric);
  nlohmann::json sing = nlohmann::json::array();
  for (const Singularity& s : field.singularities) {
    const auto& p = mesh.point(mesh.vertex_handle(s.vertex));
    sing.push_back({{"vertex", s.vertex}, {"index", s.index}, {"boundary", s.boundary},
                    {"position", {p[0], p[1], p[2]}}});
  }
  j["singularities"] = std::move(sing);
  j["index_sum"] = static_cast<double>(field.indexSum) / N;
  return j;
}

}  // namespace mf
