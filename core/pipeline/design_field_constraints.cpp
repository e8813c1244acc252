#include "core/pipeline/design_field_constraints.h"

#include <cmath>
#include <string>

namespace mf {

FieldConstraintsResult designFieldConstraints(const Mesh& mesh, const Geometry& geometry, const Design& design) {
  FieldConstraintsResult r;
  const int F = static_cast<int>(mesh.n_faces());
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
  for (std::size_t i = 0; i < design.directions.size(); ++i)
    if (!add("directions[" + std::to_string(i) + "]", design.directions[i].face, design.directions[i].direction))
      return r;
  for (std::size_t i = 0; i < design.frames.size(); ++i)
    if (!add("frames[" + std::to_string(i) + "]", design.frames[i].face, design.frames[i].d1)) return r;
  for (std::size_t i = 0; i < design.angles.size(); ++i)
    if (!add("angles[" + std::to_string(i) + "]", design.angles[i].face, design.angles[i].d1)) return r;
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
  return r;
}

}  // namespace mf
