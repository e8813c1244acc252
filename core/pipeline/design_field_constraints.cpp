#include "core/pipeline/design_field_constraints.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/metric/metric_constraints.h"

namespace mf {

bool sameRepresentative(double angle, int N) {
  const double turns = N * angle / (2 * kPi);
  return std::abs(turns - std::round(turns)) < kSameRepresentativeTol * std::max(1.0, std::abs(turns));
}

FieldConstraintsResult designFieldConstraints(const Mesh& mesh, const Geometry& geometry, const Design& design,
                                              const FieldConstraintsOptions& options) {
  FieldConstraintsResult r;
  const int F = static_cast<int>(mesh.n_faces());
  const int N = design.params.symmetry;
  auto add = [&](const std::string& where, int face, const Vec3& d) {
    if (face < 0 || face >= F) {
      r.status = Status::invalid(where + ".face: " + std::to_string(face) + " is not a face (mesh has " +
                                 std::to_string(F) + ")");
      return false;
    }
    if (!d.allFinite() || !(d.norm() > 0)) {
      r.status = Status::invalid(where + ": direction is zero or not finite");
      return false;
    }
    const Vec2 p(d.dot(geometry.e1[face]), d.dot(geometry.e2[face]));
    if (!(p.norm() > kMinInPlaneFraction * d.norm())) {
      r.status = Status::invalid(where + ": direction is (nearly) normal to face " + std::to_string(face));
      return false;
    }
    r.constraints.push_back(DirectionConstraint{face, p.normalized(), 1.0});
    return true;
  };
  if (!(options.curvature_weight >= 0) || !std::isfinite(options.curvature_weight)) {
    r.status = Status::invalid("field constraints: curvature_weight must be finite and >= 0");
    return r;
  }
  for (std::size_t i = 0; i < design.directions.size(); ++i)
    if (!add("directions[" + std::to_string(i) + "]", design.directions[i].face, design.directions[i].direction))
      return r;
  // Double constraints: d1 and d2 (Eq. 10 puts d2 at the g-angle 2kπ/N, the same representative).
  for (std::size_t i = 0; i < design.frames.size(); ++i) {
    const std::string where = "frames[" + std::to_string(i) + "]";
    if (!add(where + ".d1", design.frames[i].face, design.frames[i].d1)) return r;
    if (!add(where + ".d2", design.frames[i].face, design.frames[i].d2)) return r;
  }
  // Angle constraints: the metric puts d2 at the g-angle 2π/N from d1.
  for (std::size_t i = 0; i < design.angles.size(); ++i) {
    const std::string where = "angles[" + std::to_string(i) + "]";
    if (!add(where + ".d1", design.angles[i].face, design.angles[i].d1)) return r;
    if (!add(where + ".d2", design.angles[i].face, design.angles[i].d2)) return r;
  }
  // User curves: each segment's chord, on the faces of both its end points.
  for (std::size_t i = 0; i < design.curves.size(); ++i) {
    const auto& pts = design.curves[i].points;
    const std::string where = "curves[" + std::to_string(i) + "]";
    std::vector<Vec3> X;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (pts[k].face < 0 || pts[k].face >= F) {
        r.status = Status::invalid(where + ".points[" + std::to_string(k) + "].face: " + std::to_string(pts[k].face) +
                                   " is not a face (mesh has " + std::to_string(F) + ")");
        return r;
      }
      Vec3 x = Vec3::Zero();
      int j = 0;
      for (auto v : mesh.fv_range(mesh.face_handle(pts[k].face))) {
        const auto& q = mesh.point(v);
        x += pts[k].bary[j++] * Vec3(q[0], q[1], q[2]);
      }
      X.push_back(x);
    }
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const Vec3 d = X[k + 1] - X[k];
      if (!(d.norm() > 0)) continue;  // repeated point: no direction
      for (int face : {pts[k].face, pts[k + 1].face}) {
        const Vec2 p(d.dot(geometry.e1[face]), d.dot(geometry.e2[face]));
        if (p.norm() > kMinInPlaneFraction * d.norm()) r.constraints.push_back(DirectionConstraint{face, p.normalized(), 1.0});
      }
    }
  }
  if (design.autos.features) {
    for (const FeatureCurve& curve : geometry.curves) {
      if (curve.boundary) continue;
      for (int hi : curve.halfedges) {
        const auto h = mesh.halfedge_handle(hi);
        const auto d = mesh.point(mesh.to_vertex_handle(h)) - mesh.point(mesh.from_vertex_handle(h));
        const Vec3 T(d[0], d[1], d[2]);
        for (Mesh::FaceHandle fh : {Mesh::FaceHandle(mesh.face_handle(h)), Mesh::FaceHandle(mesh.opposite_face_handle(h))}) {
          if (!fh.is_valid()) continue;
          const int t = fh.idx();
          const Vec2 p(T.dot(geometry.e1[t]), T.dot(geometry.e2[t]));
          if (p.norm() > 0) r.constraints.push_back(DirectionConstraint{t, p.normalized(), 1.0});
        }
      }
    }
  }
  // Automatic principal-curvature frames: the S_d directions of the metric stage's own double
  // constraints (same faces, same clamped lengths), see the header.
  if (design.autos.curvature && options.curvature_weight > 0) {
    MetricConstraintsResult mc = buildMetricConstraints(mesh, geometry, design);
    if (!mc.status.ok()) {
      r.status = mc.status;
      return r;
    }
    const double lnRatioMax = std::log(design.autos.curvature_ratio_max);
    for (const LogTarget& lt : mc.constraints.doubles) {
      if (lt.source != "autos.curvature") continue;
      double w = options.curvature_weight;
      if (options.curvature_confidence) {
        const double p = 0.5 * (lt.logG(0, 0) - lt.logG(1, 1)), q = 0.5 * (lt.logG(0, 1) + lt.logG(1, 0));
        const double rho = std::hypot(p, q);  // = ln(l_big / l_small)
        w *= lnRatioMax > 0 ? std::min(1.0, rho / lnRatioMax) : 0.0;
      }
      if (!(w > 0)) continue;
      const Vec2 d1 = lt.F.col(0).normalized(), d2 = lt.F.col(1).normalized();
      if (!d1.allFinite() || !d2.allFinite()) continue;
      r.constraints.push_back(DirectionConstraint{lt.face, d1, w});
      ++r.curvatureConstraints;
      if (sameRepresentative(std::acos(std::clamp(lt.cosAngle, -1.0, 1.0)), N)) {
        r.constraints.push_back(DirectionConstraint{lt.face, d2, w});
        ++r.curvatureConstraints;
      }
    }
  }
  r.status = Status::success();
  return r;
}

}  // namespace mf
