// bench_metric: Table-1-style rows for the metric stage (paper Sec. 5, Table 1).
//   bench_metric [--design D.json] [--auto curvature,features,boundary,sizing] [--max-iter N] [--solver auto|direct|cg]
//                [--newton auto|full|strip|jacobi] [--runs N] [--warmup W] [--json] [--history]
//                [--sizing-curvature chord|geodesic] [--length-penalty cosine|log|hybrid] [--no-extrapolation] [--w-perp W] [--dump-lengths FILE] MESH...
// --w-perp W: the design's curve orthogonality weight (DesignParameters::w_perp; 0, the paper's energy, by default).
// --sizing-curvature: which κ Eq. 4 reads (mf::SizingCurvature; geodesic is the old per-side one).
// --no-extrapolation: MetricOptions::extrapolate_projected = false (the line search before).
// --length-penalty cosine|log|hybrid: how single lengths are penalized (mf::LengthPenalty; cosine: Eq. 7's P).
// --dump-lengths FILE: one tab-separated row per single-length constraint of the last mesh (face, source,
// target l, achieved l_g = 1/√(dᵀgd), |l_g − l|/l in %), for Eq. 4's also the curve, the halfedge's
// position on it (i of n), the side (0: face(h), 1: face(opposite h)) and the curve's κ there — to see
// where S_δ comes from.
// --runs N (default 1): the metric solve N times per mesh after W untimed warm-up solves (default 0);
// time_s is the median of the N (the first solve of a process also pays its page faults), with
// time_min_s, time_max_s and time_first_s (the first timed solve) beside it in --json.
// --json prints one JSON object per mesh (with the closest row of the paper's Table 1 of the same
// kind of design beside it: curvature, features + sizing, or curves);
// Prints per mesh: #T, constraint counts per type, iterations, time (constraints / metric), S_δ, θ_δ,
// alignment error p50/p90 (initial → final), peak resident memory (getrusage, whole process so far).
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/keep_freed_memory.h"
#include "core/common/timer.h"
#include "core/design/parse_design.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"

namespace {

// Rows of the paper's Table 1 (Jiang et al. 2015; their machine, times in s) used as references, by
// kind of design: dense principal-curvature double constraints (F only); features + sizing on CAD
// parts (uniform scales l, directional lengths ld and a few F); geodesic-curvature curve constraints κ.
enum class DesignKind { Curvature, FeaturesSizing, Curves };
struct PaperRow {
  const char* model;
  int faces;
  DesignKind kind;
  double time_s, size_dev_pct, angle_dev_deg;
};
const PaperRow kPaperRows[] = {
    {"Horse", 40000, DesignKind::Curvature, 11.5, 24.6, 10.7},
    {"Dragon_stand", 49000, DesignKind::Curvature, 14.1, 27.6, 14.2},
    {"Elephant", 50000, DesignKind::Curvature, 16.1, 47.8, 16.2},
    {"Bunny", 60000, DesignKind::Curvature, 45.3, 29.2, 17.4},
    {"Bimba", 100000, DesignKind::Curvature, 57.9, 36.1, 16.6},
    {"Pegasus", 100000, DesignKind::Curvature, 52.8, 40.2, 16.1},
    {"Dragon", 139000, DesignKind::Curvature, 51.2, 38.8, 14.9},
    {"Lucy", 300000, DesignKind::Curvature, 166, 33.3, 13.2},
    {"Fandisk", 30000, DesignKind::FeaturesSizing, 130, 0.588, 0.0273},
    {"Cad-part", 20000, DesignKind::FeaturesSizing, 65.1, 6.55, 0.0349},
    {"Smooth-feature", 10000, DesignKind::Curves, 14.3, 0.0773, 21.9},
    {"Sharp-sphere", 20000, DesignKind::Curves, 12.7, 1.18, 15.8},
    {"Sydney", 39000, DesignKind::Curves, 162, 2.69, 7.13e-3},
};

// The paper's row for the same model (file name starting with the model's name, any case) if it has
// one of this kind of design, else the row of the same kind closest in #T (ratio).
const PaperRow& closestPaperRow(const std::string& mesh, size_t faces, DesignKind kind) {
  const PaperRow* best = nullptr;
  auto lower = [](std::string v) {
    for (char& ch : v) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return v;
  };
  const std::string name = lower(mesh);
  for (const PaperRow& r : kPaperRows)
    if (r.kind == kind && name.rfind(lower(r.model) + ".", 0) == 0) return r;
  for (const PaperRow& r : kPaperRows) {
    if (r.kind != kind) continue;
    if (!best || std::abs(std::log(double(r.faces) / faces)) < std::abs(std::log(double(best->faces) / faces))) best = &r;
  }
  return *best;
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double peakMemoryMB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kilobytes
}

// --dump-lengths: the Eq. 4 rows are matched to their curve halfedge by walking the curves in
// buildMetricConstraints' order (curve, halfedge, side; boundary sides have no face).
void dumpLengthTable(const std::string& file, const mf::Mesh& mesh, const mf::Geometry& g,
                     const mf::MetricConstraints& c, const mf::MetricResult& r) {
  std::FILE* out = std::fopen(file.c_str(), "w");
  if (!out) {
    std::fprintf(stderr, "bench_metric: cannot write %s\n", file.c_str());
    return;
  }
  std::fprintf(out, "i\tface\tsource\tl\tl_g\tdev_pct\tcurve\tpos\tn\tclosed\tside\tkappa\n");
  std::map<int, std::vector<std::array<double, 6>>> byFace;  // face -> (curve, pos, n, closed, side, kappa)
  for (size_t ci = 0; ci < g.curves.size(); ++ci) {
    const mf::FeatureCurve& fc = g.curves[ci];
    for (size_t k = 0; k < fc.halfedges.size(); ++k) {
      const auto h = mesh.halfedge_handle(fc.halfedges[k]);
      int side = 0;
      for (auto s : {h, mesh.opposite_halfedge_handle(h)}) {
        if (!mesh.is_boundary(s))
          byFace[mesh.face_handle(s).idx()].push_back(
              {double(ci), double(k), double(fc.halfedges.size()), fc.closed ? 1.0 : 0.0, double(side), g.curveKappa[s.idx()]});
        ++side;
      }
    }
  }
  std::map<int, size_t> used;
  for (size_t i = 0; i < c.lengths.size(); ++i) {
    const mf::LengthConstraint& L = c.lengths[i];
    const double lg = 1 / std::sqrt(L.d.dot(mf::expSym(r.metric.logG[L.face]) * L.d));
    std::fprintf(out, "%zu\t%d\t%s\t%.9g\t%.9g\t%.6g", i, L.face, L.source.c_str(), L.l, lg, std::abs(lg - L.l) / L.l * 100);
    const auto it = byFace.find(L.face);
    const bool eq4 = L.source.find("Eq. 4") != std::string::npos;
    if (eq4 && it != byFace.end() && used[L.face] < it->second.size()) {
      const auto& a = it->second[used[L.face]++];
      std::fprintf(out, "\t%d\t%d\t%d\t%d\t%d\t%.9g\n", int(a[0]), int(a[1]), int(a[2]), int(a[3]), int(a[4]), a[5]);
    } else {
      std::fprintf(out, "\t-1\t-1\t-1\t-1\t-1\tnan\n");
    }
  }
  std::fclose(out);
}

}  // namespace

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  mf::Design design;
  mf::MetricOptions mopt;
  std::string autoList = "none";
  std::vector<std::string> paths;
  bool history = false, json = false;
  int runs = 1, warmup = 0;
  std::string dumpLengths;
  mf::MetricConstraintOptions copt;
  std::optional<mf::LengthPenalty> lengthPenalty;  // default: MetricConstraints'
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--design" && i + 1 < argc) {
      std::ifstream in(argv[++i], std::ios::binary);
      std::stringstream text;
      text << in.rdbuf();
      mf::DesignResult parsed = mf::parseDesign(text.str());
      if (!in || !parsed.status.ok()) {
        std::fprintf(stderr, "bench_metric: bad design %s: %s\n", argv[i], parsed.status.message.c_str());
        return 2;
      }
      design = parsed.design;
      autoList = "design";
    } else if (a == "--auto" && i + 1 < argc) {
      const std::string list = argv[++i];
      autoList = list;
      design.autos.curvature = design.autos.curvature || list.find("curvature") != std::string::npos;
      design.autos.features = design.autos.features || list.find("features") != std::string::npos;
      design.autos.boundary = design.autos.boundary || list.find("boundary") != std::string::npos;
      design.autos.feature_sizing = design.autos.feature_sizing || list.find("sizing") != std::string::npos;
    } else if (a == "--w-perp" && i + 1 < argc) {
      design.params.w_perp = std::atof(argv[++i]);
    } else if (a == "--max-iter" && i + 1 < argc) {
      mopt.max_iterations = std::atoi(argv[++i]);
    } else if (a == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--warmup" && i + 1 < argc) {
      warmup = std::max(0, std::atoi(argv[++i]));
    } else if (a == "--sizing-curvature" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v == "chord") copt.sizing_curvature = mf::SizingCurvature::Chord;
      else if (v == "geodesic") copt.sizing_curvature = mf::SizingCurvature::SideGeodesic;
      else {
        std::fprintf(stderr, "bench_metric: --sizing-curvature chord|geodesic, got %s\n", v.c_str());
        return 2;
      }
    } else if (a == "--length-penalty" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v == "log") lengthPenalty = mf::LengthPenalty::Log;
      else if (v == "cosine") lengthPenalty = mf::LengthPenalty::CosineLaw;
      else if (v == "hybrid") lengthPenalty = mf::LengthPenalty::Hybrid;
      else {
        std::fprintf(stderr, "bench_metric: --length-penalty cosine|log|hybrid, got %s\n", v.c_str());
        return 2;
      }
    } else if (a == "--no-extrapolation") {
      mopt.extrapolate_projected = false;
    } else if (a == "--dump-lengths" && i + 1 < argc) {
      dumpLengths = argv[++i];
    } else if (a == "--json") {
      json = true;
    } else if (a == "--history") {
      history = true;
    } else if (a == "--solver" && i + 1 < argc) {
      const std::string v = argv[++i];
      mopt.linear_solver = v == "cg"       ? mf::MetricLinearSolver::ConjugateGradient
                           : v == "direct" ? mf::MetricLinearSolver::Direct
                                           : mf::MetricLinearSolver::Auto;
    } else if (a == "--newton" && i + 1 < argc) {
      const std::string v = argv[++i];
      mopt.newton_solver = v == "full"    ? mf::MetricNewtonSolver::Full
                           : v == "strip" ? mf::MetricNewtonSolver::Strip
                           : v == "jacobi" ? mf::MetricNewtonSolver::StripJacobi
                                          : mf::MetricNewtonSolver::Auto;
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: bench_metric [--design D.json] [--auto curvature,features,boundary,sizing] [--max-iter N] [--solver auto|direct|cg] [--newton auto|full|strip|jacobi] [--runs N] [--warmup W] [--json] [--history] [--sizing-curvature chord|geodesic] [--length-penalty cosine|log|hybrid] [--no-extrapolation] [--w-perp W] [--dump-lengths FILE] MESH...\n");
      return 0;
    } else {
      paths.push_back(a);
    }
  }
  if (paths.empty()) {
    std::fprintf(stderr, "bench_metric: no mesh given (see --help)\n");
    return 2;
  }
  if (!json)
    std::printf("%-22s %8s %6s %6s %6s %6s %6s %5s %5s %8s %8s %9s %9s %19s %8s %s\n", "mesh", "#T", "S_s", "dbl",
              "len", "ang", "A_c", "it", "conv", "t_cons", "t_metric", "S_d(%)", "th_d(deg)", "align p50/p90",
              "peakMB", "status");
  for (const std::string& path : paths) {
    mf::LoadMeshResult lm = mf::loadMeshFromFile(path);
    if (!lm.status.ok()) {
      std::printf("%-22s load failed: %s\n", path.c_str(), lm.status.message.c_str());
      continue;
    }
    // The geometry options the pipeline derives from the design (run_pipeline.cpp), so the
    // constraints are the CLI's.
    mf::GeometryOptions gopt;
    gopt.feature_angle_deg = design.params.feature_angle_deg;
    gopt.feature_min_length_rel = design.params.feature_min_length_rel;
    gopt.curvature_tensor = design.autos.curvature;
    gopt.curvature_radius_rel = design.autos.curvature_radius_rel;
    mf::GeometryResult gr = mf::computeGeometry(lm.mesh, gopt);
    if (!gr.status.ok()) {
      std::printf("%-22s geometry failed: %s\n", path.c_str(), gr.status.message.c_str());
      continue;
    }
    mf::Timer tc;
    mf::MetricConstraintsResult cr = mf::buildMetricConstraints(lm.mesh, gr.geometry, design, copt);
    if (lengthPenalty) cr.constraints.length_penalty = *lengthPenalty;
    const double tCons = tc.seconds();
    if (!cr.status.ok()) {
      std::printf("%-22s constraints failed: %s\n", path.c_str(), cr.status.message.c_str());
      continue;
    }
    const mf::MetricConstraints& c = cr.constraints;
    for (int w = 0; w < warmup; ++w) mf::optimizeMetric(lm.mesh, gr.geometry, c, mopt);
    std::vector<double> times, cpus;
    mf::MetricResult r;
    for (int k = 0; k < runs; ++k) {
      const std::clock_t cpu0 = std::clock();
      r = mf::optimizeMetric(lm.mesh, gr.geometry, c, mopt);
      cpus.push_back(double(std::clock() - cpu0) / CLOCKS_PER_SEC);
      times.push_back(r.time_s);
    }
    const double timeFirst = times.front();
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      const std::size_t n = v.size();
      return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    };
    const double cpuMetric = median(cpus);
    r.time_s = median(times);
    const char* name = std::strrchr(path.c_str(), '/');
    if (!dumpLengths.empty()) dumpLengthTable(dumpLengths, lm.mesh, gr.geometry, c, r);
    if (json) {
      const DesignKind kind = design.autos.curvature        ? DesignKind::Curvature
                              : design.autos.feature_sizing ? DesignKind::FeaturesSizing
                                                            : DesignKind::Curves;
      const PaperRow& p = closestPaperRow(name ? name + 1 : path, lm.mesh.n_faces(), kind);
      nlohmann::json j;
      j["bench"] = "metric";
      j["mesh"] = name ? name + 1 : path;
      j["faces"] = lm.mesh.n_faces();
      j["design"] = autoList;
      j["constraints"] = {{"scales", c.scales.size()}, {"doubles", c.doubles.size()}, {"lengths", c.lengths.size()},
                          {"angles", c.angles.size()}, {"curves", c.curves.size()}};
      j["iterations"] = r.iterations;
      j["converged"] = r.converged;
      j["linear"] = r.linear;
      j["status"] = mf::statusCodeName(r.status.code);
      j["time_constraints_s"] = tCons;
      j["time_s"] = r.time_s;  // median of the runs
      j["runs"] = runs;
      j["warmup"] = warmup;
      j["time_first_s"] = timeFirst;
      j["time_min_s"] = *std::min_element(times.begin(), times.end());
      j["time_max_s"] = *std::max_element(times.begin(), times.end());
      j["cpu_s"] = cpuMetric;
      j["energy_initial"] = num(r.energy_initial);
      j["energy_final"] = num(r.energy_final);
      j["gradient_rel"] = num(r.gradient_final / r.gradient_initial);
      j["size_deviation_pct"] = num(r.size_deviation_pct);
      j["angle_deviation_deg"] = num(r.angle_deviation_deg);
      j["alignment_error_p50"] = num(r.alignment_error_p50);
      j["alignment_error_p90"] = num(r.alignment_error_p90);
      j["peak_mb"] = peakMemoryMB();
      j["cg_iterations"] = r.cg_iterations;
      j["start_from_linearized"] = r.start_from_linearized;
      j["factorizations"] = r.factorizations;
      j["cg_iterations_discarded"] = r.cg_iterations_discarded;
      j["strip"] = r.strip;
      j["strip_faces"] = r.strip_faces;
      j["strip_jacobi"] = r.strip_jacobi;
      j["strip_factorizations"] = r.strip_factorizations;
      j["profile_cpu_s"] = {{"build", r.time_build_s}, {"assembly", r.time_assembly_s}, {"factor", r.time_factor_s},
                            {"solve", r.time_solve_s}, {"energy", r.time_energy_s}};
      j["paper"] = {{"model", p.model}, {"faces", p.faces}, {"time_s", p.time_s}, {"size_deviation_pct", p.size_dev_pct},
                    {"angle_deviation_deg", p.angle_dev_deg}};
      std::printf("%s\n", j.dump().c_str());
      std::fflush(stdout);
      continue;
    }
    char align[64];
    std::snprintf(align, sizeof align, "%.3g/%.3g", r.alignment_error_p50, r.alignment_error_p90);
    std::printf("%-22s %8zu %6zu %6zu %6zu %6zu %6zu %5d %5s %8.3f %8.3f %9.3g %9.3g %19s %8.1f %s%s\n",
                name ? name + 1 : path.c_str(), lm.mesh.n_faces(), c.scales.size(), c.doubles.size(), c.lengths.size(),
                c.angles.size(), c.curves.size(), r.iterations, r.converged ? "yes" : "no", tCons, r.time_s,
                r.size_deviation_pct, r.angle_deviation_deg, align, peakMemoryMB(),
                mf::statusCodeName(r.status.code), r.linear ? " (linear)" : "");
    if (!std::isnan(r.alignment_error_initial_p50))
      std::printf("%-22s   alignment error with g = I: p50 %.3g p90 %.3g; energy %.4g -> %.4g\n", "",
                  r.alignment_error_initial_p50, r.alignment_error_initial_p90, r.energy_initial, r.energy_final);
    else
      std::printf("%-22s   energy %.4g -> %.4g\n", "", r.energy_initial, r.energy_final);
    {
      const DesignKind kind = design.autos.curvature        ? DesignKind::Curvature
                              : design.autos.feature_sizing ? DesignKind::FeaturesSizing
                                                            : DesignKind::Curves;
      const PaperRow& p = closestPaperRow(name ? name + 1 : path, lm.mesh.n_faces(), kind);
      std::printf("%-22s   paper Table 1, closest row of this kind: %s, #T %d, %.3g s, S_d %.3g %%, th_d %.3g deg\n", "", p.model,
                  p.faces, p.time_s, p.size_dev_pct, p.angle_dev_deg);
    }
    std::printf("%-22s   cpu %.3f s; profile: build %.3f assembly %.3f factor %.3f (%d) solve %.3f energy %.3f cg %d\n", "", cpuMetric,
                r.time_build_s, r.time_assembly_s, r.time_factor_s, r.factorizations, r.time_solve_s, r.time_energy_s,
                r.cg_iterations);
    std::printf("%-22s   cg iterations discarded (earlier factorization reached the cap): %d\n", "", r.cg_iterations_discarded);
    if (r.strip)
      std::printf("%-22s   strip Newton system: %d faces, %d dense factorizations\n", "", r.strip_faces, r.strip_factorizations);
    if (history) {
      std::printf("%-22s   energy parts: smoothness %.6g scale %.6g direction %.6g curve %.6g\n", "", r.energy_smoothness,
                  r.energy_scale, r.energy_direction, r.energy_curve);
      std::printf("%-22s   energy history:", "");
      for (double e : r.energy_history) std::printf(" %.6g", e);
      std::printf("\n%-22s   %s\n", "", r.status.message.c_str());
    }
    std::fflush(stdout);
  }
  return 0;
}
