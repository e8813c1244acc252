// metricReportToJson: the report's "metric" object (DESIGN.md "Report JSON keys").
#include <cmath>

#include "core/metric/optimize_metric.h"

namespace mf {

nlohmann::json metricReportToJson(const MetricResult& r) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["iterations"] = r.iterations;
  j["converged"] = r.converged;
  j["energy_initial"] = num(r.energy_initial);
  j["energy_final"] = num(r.energy_final);
  j["size_deviation_pct"] = num(r.size_deviation_pct);
  j["angle_deviation_deg"] = num(r.angle_deviation_deg);
  j["alignment_error_p50"] = num(r.alignment_error_p50);
  j["alignment_error_p90"] = num(r.alignment_error_p90);
  nlohmann::json hist = nlohmann::json::array();
  for (double e : r.energy_history) hist.push_back(num(e));
  j["energy_history"] = hist;
  j["linear"] = r.linear;
  j["gradient_initial"] = num(r.gradient_initial);
  j["gradient_final"] = num(r.gradient_final);
  j["factorizations"] = r.factorizations;
  j["cg_iterations"] = r.cg_iterations;
  // Which linear systems Newton solved (optimize_metric.h, MetricNewtonSolver); "none" for a linear design.
  j["newton_system"] = r.linear ? "none" : r.strip_jacobi ? "strip_jacobi" : r.strip ? "strip" : "full";
  j["strip_faces"] = r.strip_faces;
  j["strip_factorizations"] = r.strip_factorizations;
  j["time_s"] = r.time_s;
  return j;
}

}  // namespace mf
