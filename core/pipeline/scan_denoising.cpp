#include "core/pipeline/scan_denoising.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>

#include "core/field/field_indices.h"
#include "core/geometry/smooth_mesh.h"

namespace mf {

ScanNoise measureScanNoise(const Mesh& mesh, const Mesh& smoothed, double quads) {
  ScanNoise n;
  n.curvature = totalAbsoluteCurvature(mesh);
  n.smoothedCurvature = totalAbsoluteCurvature(smoothed);
  if (quads > 0) n.turnsPerQuad = std::max(0.0, n.curvature - n.smoothedCurvature) / (kPi / 2) / quads;
  return n;
}

ScanNoise measureScanNoise(const Mesh& mesh, const Geometry& geometry, const std::vector<Vec3>& smoothedPositions,
                           double quads) {
  ScanNoise n;
  for (auto v : mesh.vertices())
    if (!mesh.is_boundary(v)) n.curvature += std::abs(geometry.angleDefect[v.idx()]);
  n.smoothedCurvature = totalAbsoluteCurvature(mesh, smoothedPositions);
  if (quads > 0) n.turnsPerQuad = std::max(0.0, n.curvature - n.smoothedCurvature) / (kPi / 2) / quads;
  return n;
}

TransferredField transferFieldToInput(const Mesh& mesh, const Geometry& geometry, const Geometry& smoothedGeometry,
                                      const FrameField& smoothedField, const Connection& smoothedConnection,
                                      const Metric& smoothedMetric) {
  TransferredField r;
  try {
    const int F = static_cast<int>(mesh.n_faces());
    const int E = static_cast<int>(mesh.n_edges());
    if (static_cast<int>(smoothedField.frame.size()) != F || static_cast<int>(smoothedConnection.toBasis.size()) != F ||
        static_cast<int>(smoothedConnection.angle.size()) != E || static_cast<int>(smoothedGeometry.thetaBar.size()) != E ||
        static_cast<int>(geometry.thetaBar.size()) != E) {
      r.status = Status::internal("scan denoising: the smoothed copy's field does not match the mesh");
      return r;
    }
    const FaceData<Mat2> A = faceMapToInput(smoothedGeometry, geometry);
    r.field = smoothedField;
    r.connection.toBasis.resize(F);
    const bool withMetric = static_cast<int>(smoothedMetric.logG.size()) == F;
    r.metric.logG.assign(F, Mat2::Zero());
    for (int t = 0; t < F; ++t) {
      const Mat2 Ainv = A[t].inverse();
      for (Vec2& v : r.field.frame[t]) v = A[t] * v;
      r.connection.toBasis[t] = smoothedConnection.toBasis[t] * Ainv;
      if (withMetric) r.metric.logG[t] = logSym(Ainv.transpose() * expSym(smoothedMetric.logG[t]) * Ainv);
    }
    // angle − θ̄ (the metric's correction) kept; θ̄ of the smoothed copy re-expressed as the input's
    // plus the wrapped difference.
    r.connection.angle.assign(E, 0.0);
    for (int e = 0; e < E; ++e)
      r.connection.angle[e] = geometry.thetaBar[e] + wrapAngle(smoothedGeometry.thetaBar[e] - geometry.thetaBar[e]) +
                              (smoothedConnection.angle[e] - smoothedGeometry.thetaBar[e]);
    FieldIndicesResult idx = fieldIndices(mesh, geometry, r.connection, r.field.angle, r.field.symmetry);
    if (!idx.status.ok()) {
      r.status = idx.status;
      return r;
    }
    r.field.index = std::move(idx.index);
    r.field.singularities = std::move(idx.singularities);
    r.field.indexSum = idx.indexSum;
    r.status = Status::success();
  } catch (const std::bad_alloc&) {
    r.status = Status::invalid("scan denoising: out of memory");
  } catch (const std::exception& e) {
    r.status = Status::internal(std::string("scan denoising: ") + e.what());
  }
  return r;
}

void replaceFeatureCurves(Geometry& geometry, const Geometry& smoothedGeometry) {
  geometry.feature = smoothedGeometry.feature;
  geometry.curves = smoothedGeometry.curves;
  geometry.corner = smoothedGeometry.corner;
  geometry.curveKappa = smoothedGeometry.curveKappa;
}

}  // namespace mf
