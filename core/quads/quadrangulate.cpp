#include "core/quads/quadrangulate.h"

#include <cstdio>
#include <sstream>

namespace mf {

QuadrangulateResult quadrangulate(const Mesh& mesh, const Geometry& geometry, const FrameField& field,
                                  const ParameterizeOptions& options, const ProgressCallback& progress,
                                  const ExtractQuadsOptions& extraction) {
  QuadrangulateResult r;
  CutGraphResult cut = computeCutGraph(mesh, geometry, field);
  if (!cut.status.ok()) {
    r.status = cut.status;
    return r;
  }
  ParameterizeResult param = parameterize(mesh, geometry, cut.cut, options, progress);
  if (!param.status.ok()) {
    r.status = param.status;
    return r;
  }
  r.map = param.map;
  r.gridSpacing = param.gridSpacing;
  r.parameterizationSeconds = param.seconds;
  r.integerVariables = param.integerVariables;
  r.unroundable = param.unroundable;
  r.foldingRoundings = param.foldingRoundings;
  r.droppedIsoLines = param.droppedIsoLines;
  r.solves = param.solves;
  r.foldsBeforeRounding = param.foldsBeforeRounding;
  r.maxIntegerResidual = param.maxIntegerResidual;
  for (int s : cut.cut.singularity) r.singularities += s != 0;
  if (reportProgress(progress, "quads", 0.0, "extracting")) {
    r.status = Status::cancelled();
    return r;
  }
  QuadExtractionResult ex = extractQuads(mesh, geometry, r.map, extraction);
  if (!ex.status.ok()) {
    r.status = ex.status;
    return r;
  }
  r.quads = std::move(ex.quads);
  r.problems = std::move(ex.problems);
  r.repairs = std::move(ex.repairs);
  r.mapProblems = std::move(ex.mapProblems);
  r.extractionSeconds = ex.seconds;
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
  for (const auto& f : q.quads) out << "f " << f[0] + 1 << ' ' << f[1] + 1 << ' ' << f[2] + 1 << ' ' << f[3] + 1 << '\n';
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
