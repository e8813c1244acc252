#include "core/quads/quadrangulate.h"

#include "core/quads/refine_for_parameterization.h"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <tuple>
#include <optional>
#include <utility>
#include <sstream>
#include <memory>

namespace mf {

namespace {

// A map whose repair left holes open, had to remesh a whole component (each triangle split into
// quads, valid but not the field-aligned grid) or closed a region over more than
// kCoarseRepairFraction of the faces with one patch is tried again on a finer grid: a coarse grid
// has fewer integer points than the singularities and curves need, and the folds it forces are its
// own. Each retry asks for kRetryQuadFactor times the quads (up to 8× after three), as long as the
// work cap allows. The best attempt is kept: a clean one first, then one with a coarse patch, then
// one with holes left open (reported), then a remeshed one; among equals the fewest faces around
// open holes, then the smallest largest patch, then the earliest. The report says how many retries
// were made and the grid spacing kept. Measured (CLI, --auto curvature,features,boundary, before →
// after): hele_shaw, whose fingers and necks are a few default cells wide, left a 112-edge hole
// open at 1.5² = 2.25× the default density and is clean at 4× (4,368 quads, largest patch 133
// faces, 4.9 s CPU against 9.7 s); fandisk's one retry at 2× repairs 15 quads instead of 58
// (Hausdorff 0.0068 against 0.0164); bob_small had one patch over 237 of its 500 faces (Hausdorff
// 0.13 of the diagonal) at the default 100 quads and at 2× none over 50 (Hausdorff 0.039, min
// scaled Jacobian 0.10 → 0.36); cat_head's largest patch 44 of 248 faces → 23 (Hausdorff 0.128 →
// 0.026). web/src/quad_status.js calls a result 'coarse' by the same rule (the largest patch).
constexpr int kMaxDensityRetries = 3;
constexpr double kRetryQuadFactor = 2.0;
constexpr double kCoarseRepairFraction = 0.1;

// Lower is better: (0 clean | 1 clean but a repair patch over more than kCoarseRepairFraction of the
// faces | 2 holes left open | 3 a component remeshed, then faces around open holes, then the largest
// patch's faces).
std::tuple<int, std::size_t, std::size_t> outcome(const std::vector<QuadProblem>& repairs,
                                                  const std::vector<QuadProblem>& problems, std::size_t faces) {
  bool remeshed = false;
  std::size_t largest = 0;
  for (const QuadProblem& p : repairs) {
    remeshed = remeshed || p.kind == "remeshed_component";
    largest = std::max(largest, p.count);
  }
  std::size_t open = 0;
  for (const QuadProblem& p : problems) open += p.count;
  const bool coarse = largest > kCoarseRepairFraction * static_cast<double>(faces);
  return {remeshed ? 3 : !problems.empty() ? 2 : coarse ? 1 : 0, open, largest};
}

}  // namespace

// The grid spacing parameterize() picks (its formula, on the input's frames): the default spacing the
// thin-strip rule and the refinement are measured against.
double defaultGridSpacing(const Mesh& mesh, const Geometry& geometry, const FrameField& field,
                          const ParameterizeOptions& options) {
  const long nF = static_cast<long>(mesh.n_faces());
  double paramArea = 0;
  for (long t = 0; t < nF && t < static_cast<long>(field.frame.size()); ++t) {
    Mat2 F;
    F.col(0) = field.frame[t][0];
    F.col(1) = field.frame[t][1];
    paramArea += geometry.area[t] / std::abs(F.determinant());
  }
  if (options.quad_size) return *options.quad_size;
  const long target = options.target_quads ? *options.target_quads
                                           : std::max<long>(options.default_min_quads,
                                                            nF / std::max<long>(1, options.default_faces_per_quad));
  return std::sqrt(paramArea / static_cast<double>(target));
}

QuadSpacing quadSpacing(const Mesh& mesh, const Geometry& geometry, const FrameField& field,
                        const ParameterizeOptions& options, const RefineOptions& refineIn) {
  const RefineOptions& refine = refineIn;
  QuadSpacing q;
  q.h = defaultGridSpacing(mesh, geometry, field, options);
  if (!(q.h > 0) || !std::isfinite(q.h)) return q;
  // Thin strips: with neither a density nor a cell size given, a cell at most 1/strip_cells of the
  // width of the one-triangle strips between curves (when they cover at least strip_area_share of the
  // surface), and at least the default / max_strip_refinement (≤ its square times the quads).
  if (refine.thin_strips && !options.target_quads && !options.quad_size) {
    const StripWidth strip = featureStripWidth(mesh, geometry, field);
    q.stripWidth = strip.width;
    if (strip.areaShare >= refine.strip_area_share && strip.width > 0 && strip.width / refine.strip_cells < q.h) {
      q.h = std::max(q.h / refine.max_strip_refinement, strip.width / refine.strip_cells);
      q.stripSpacing = q.h;
    }
  }
  // Refinement: only when some edge is longer than trigger_cells cells; then every edge to max_edge_cells.
  if (refine.max_edge_cells > 0 && longestEdge(mesh, geometry, field) > refine.trigger_cells * q.h)
    q.refineEdge = refine.max_edge_cells * q.h;
  return q;
}

void mapQuadsToInput(QuadrangulateResult& r, const FaceData<int>& parent, std::shared_ptr<const Mesh> refinedMesh) {
  const int n = static_cast<int>(parent.size());
  auto up = [&](int f) { return f >= 0 && f < n ? parent[f] : f; };
  for (int& f : r.quads.sourceFace) f = up(f);
  for (auto* list : {&r.problems, &r.repairs, &r.mapProblems})
    for (QuadProblem& p : *list) {
      std::vector<int> faces;
      for (int f : p.faces)
        if (std::find(faces.begin(), faces.end(), up(f)) == faces.end()) faces.push_back(up(f));
      p.faces = std::move(faces);
      p.message += " (counted on the mesh refined for the parameterization)";
    }
  {  // every gap face (not up to 20): deduplicated through a mark per input face
    std::vector<int> faces;
    std::vector<char> seen;
    for (int f : r.curves.faces) {
      const int g = up(f);
      if (g < 0) continue;
      if (g >= static_cast<int>(seen.size())) seen.resize(g + 1, 0);
      if (!seen[g]) seen[g] = 1, faces.push_back(g);
    }
    r.curves.faces = std::move(faces);
  }
  for (int& f : r.map.flippedFaces) f = up(f);
  std::sort(r.map.flippedFaces.begin(), r.map.flippedFaces.end());
  r.map.flippedFaces.erase(std::unique(r.map.flippedFaces.begin(), r.map.flippedFaces.end()), r.map.flippedFaces.end());
  r.parentFace = parent;
  r.refinedMesh = std::move(refinedMesh);
  int maxParent = -1;
  for (int p : parent) maxParent = std::max(maxParent, p);
  std::vector<int> count(maxParent + 1, 0);
  for (int p : parent) ++count[p];
  r.refinedFaces = 0;
  for (int c : count) r.refinedFaces += c > 1;
}

int quadOutcomeClass(const QuadrangulateResult& r, std::size_t faces) {
  return std::get<0>(outcome(r.repairs, r.problems, faces));
}

QuadrangulateResult quadrangulate(const Mesh& mesh, const Geometry& geometry, const FrameField& field,
                                  const ParameterizeOptions& options, const ProgressCallback& progress,
                                  const ExtractQuadsOptions& extraction) {
  QuadrangulateResult r;
  CutGraphResult cut = computeCutGraph(mesh, geometry, field);
  if (!cut.status.ok()) {
    r.status = cut.status;
    return r;
  }
  ParameterizeOptions attemptOptions = options;
  double paramSeconds = 0, extractSeconds = 0;
  int solves = 0;
  ParameterizeResult work;  // the attempts not kept: their work counters
  std::optional<std::tuple<int, std::size_t, std::size_t>> best;
  for (int attempt = 0; attempt <= kMaxDensityRetries; ++attempt) {
    ParameterizeResult param = parameterize(mesh, geometry, cut.cut, attemptOptions, progress);
    if (!param.status.ok()) {
      r.status = param.status;
      return r;
    }
    paramSeconds += param.seconds;
    solves += param.solves;
    const int attemptSolves = param.solves;
    const int attemptRuns = 1 + param.restarts;  // the first run and its restarts (iso / rounding relaxation)
    if (reportProgress(progress, "quads", 0.0, attempt ? "extracting (finer grid)" : "extracting")) {
      r.status = Status::cancelled();
      return r;
    }
    QuadExtractionResult ex = extractQuads(mesh, geometry, param.map, extraction);
    if (!ex.status.ok()) {
      r.status = ex.status;
      return r;
    }
    extractSeconds += ex.seconds;
    r.densityRetries = attempt;
    const double h = param.gridSpacing;
    const auto o = outcome(ex.repairs, ex.problems, mesh.n_faces());
    if (!best || o < *best) {
      best = o;
      r.map = std::move(param.map);
      r.gridSpacing = param.gridSpacing;
      r.integerVariables = param.integerVariables;
      r.unroundable = param.unroundable;
      r.foldingRoundings = param.foldingRoundings;
      r.droppedIsoLines = param.droppedIsoLines + param.relaxedIsoLines;
      r.foldsBeforeRounding = param.foldsBeforeRounding;
      r.maxIntegerResidual = param.maxIntegerResidual;
      r.quads = std::move(ex.quads);
      r.problems = std::move(ex.problems);
      r.repairs = std::move(ex.repairs);
      r.mapProblems = std::move(ex.mapProblems);
      if (attempt > 0) addParameterizeWork(work, r.parameterization);
      r.parameterization = std::move(param);
    } else {
      addParameterizeWork(work, param);
    }
    if (std::get<0>(o) == 0) break;
    // The work cap (ParameterizeOptions::max_factorizations): a retry costs at least one run of this
    // attempt (its restarts are skipped within the retry once they would pass the cap, parameterize.h).
    // Counting the whole attempt instead (restarts included) skipped the retry of the Taubin-smoothed
    // dragon (bench_quads_param, default density: 98 factorizations in 4 runs, 62 left of 160, a
    // patch over 3,878 of 24,984 faces kept); now the retry runs (135 in all, 9,071 quads, kept).
    const int runSolves = (attemptSolves + attemptRuns - 1) / attemptRuns;
    if (attempt < kMaxDensityRetries && solves + runSolves > options.max_factorizations) {
      r.workCapped = true;
      break;
    }
    attemptOptions.max_factorizations = options.max_factorizations - solves;
    // The same map, finer: h shrinks by √kRetryQuadFactor (#quads ∝ 1/h²).
    attemptOptions.target_quads.reset();
    attemptOptions.quad_size = h / std::sqrt(kRetryQuadFactor);
  }
  r.solves = solves;
  addParameterizeWork(r.parameterization, work);
  r.workCapped = r.workCapped || r.parameterization.workCapped;
  r.extractionSeconds = extractSeconds;
  r.parameterizationSeconds = paramSeconds;
  for (int s : cut.cut.singularity) r.singularities += s != 0;
  // The coverage is measured on the quads as returned: by the snap, or here when it is off.
  if (extraction.snap_to_curves)
    r.snapped = snapQuadsToCurves(mesh, geometry, r.quads, r.parameterization.curveEdgeState, r.curves);
  else
    r.curves = measureCurveCoverage(mesh, geometry, r.quads, r.parameterization.curveEdgeState);
  r.quality = measureQuadQuality(mesh, geometry, cut.cut, r.quads, r.gridSpacing, r.problems.empty());
  r.quality.repairedRegions = r.repairs.size();
  for (const auto& p : r.repairs) r.quality.repairedQuads += p.quadsFilled;
  reportProgress(progress, "quads", 1.0, std::to_string(r.quality.count) + " quads");
  return r;
}

std::string quadMeshToObj(const QuadMesh& q) {
  std::ostringstream out;
  out << "# metricframe quad mesh: " << q.positions.size() << " vertices, " << q.quads.size() << " quads\n";
  char buf[96];
  for (const auto& p : q.positions) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p.x(), p.y(), p.z());
    out << buf;
  }
  // Repair patches as OBJ groups ("g repair_K", K the patch's index in report quads.repairs; "g grid"
  // for the field's own grid), written only when a patch is there: a clean mesh's file has no groups.
  const bool groups = q.patch.size() == q.quads.size() && std::any_of(q.patch.begin(), q.patch.end(), [](int p) { return p >= 0; });
  int group = -2;
  for (std::size_t i = 0; i < q.quads.size(); ++i) {
    if (groups && q.patch[i] != group) {
      group = q.patch[i];
      out << (group < 0 ? std::string("g grid") : "g repair_" + std::to_string(group)) << '\n';
    }
    const auto& f = q.quads[i];
    out << "f " << f[0] + 1 << ' ' << f[1] + 1 << ' ' << f[2] + 1 << ' ' << f[3] + 1 << '\n';
  }
  return out.str();
}

std::string uvMeshToObj(const Mesh& mesh, const SeamlessMap& map) {
  std::ostringstream out;
  out << "# metricframe parameterization: per-corner uv (integer iso-lines are the quad edges)\n";
  char buf[96];
  for (auto v : mesh.vertices()) {
    auto p = mesh.point(v);
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
    out << buf;
  }
  for (const auto& corners : map.uv)
    for (const auto& uv : corners) {
      std::snprintf(buf, sizeof buf, "vt %.9g %.9g\n", uv.x(), uv.y());
      out << buf;
    }
  long corner = 1;
  for (auto f : mesh.faces()) {
    out << 'f';
    for (int v : faceCorners(mesh, f)) out << ' ' << v + 1 << '/' << corner++;
    out << '\n';
  }
  return out.str();
}

}  // namespace mf
