#include "core/pipeline/run_pipeline.h"

#include <cmath>
#include <exception>
#include <string>

#include "core/common/timer.h"
#include "core/mesh/mesh_topology.h"
#include "core/pipeline/design_field_constraints.h"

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
    // METRIC STAGE PLUGS IN HERE. When core/metric (optimizeMetric) and core/connection
    // (metricConnection, Eq. 8 / App. A) land: if options.metric, build MetricConstraints from the
    // design, run optimizeMetric (stage "metric", report key "metric{...}", timings_s.metric), store
    // its logG in result.metric, and replace euclideanConnection below by
    // metricConnection(mesh, result.geometry, result.metric). Until then options.metric is ignored
    // and g = I (the report then has no "metric" key: missing stages are absent).
    result.metric.logG.assign(mesh.n_faces(), Mat2::Zero());
    if (reportProgress(progress, "connection", 0, "Euclidean connection")) return finish(Status::cancelled());
    Timer tConnection;
    result.connection = euclideanConnection(result.geometry);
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

    // ------------------------------------------------------------ quads
    // Parameterization and quad extraction are not built yet: options.quads is refused by the
    // callers (CLI exit 2) and ignored here, so the report has no "quads" key.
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
