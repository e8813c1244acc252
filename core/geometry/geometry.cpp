// computeGeometry: see geometry.h for the conventions. Angles are computed as atan2(|a×b|, a·b)
// (or atan2 of the two frame coordinates), never acos, so they stay accurate near 0 and π.
#include "core/geometry/geometry.h"

#include <algorithm>
#include <exception>
#include <limits>
#include <string>

#include "core/geometry/curvature_tensor.h"
#include "core/geometry/feature_curves.h"

namespace mf {

namespace {

// Unsigned angle between a and b in [0, π].
double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

Status checkMesh(const Mesh& mesh) {
  if (mesh.n_faces() == 0) return Status::invalid("computeGeometry: the mesh has no faces");
  if (mesh.has_face_status() && mesh.has_vertex_status() && mesh.has_edge_status()) {
    for (auto f : mesh.all_faces())
      if (mesh.status(f).deleted())
        return Status::invalid("computeGeometry: the mesh holds deleted faces (call garbage_collection first)");
  }
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      return Status::invalid("computeGeometry: vertex " + std::to_string(v.idx()) + " has a non-finite coordinate");
  }
  for (auto f : mesh.faces())
    if (mesh.valence(f) != 3)
      return Status::invalid("computeGeometry: face " + std::to_string(f.idx()) + " is not a triangle");
  return Status::success();
}

}  // namespace

double transportAngle(const Mesh& mesh, const EdgeData<double>& edgeAngle, int edge, int fromFace) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (edge < 0 || edge >= static_cast<int>(mesh.n_edges()) || edge >= static_cast<int>(edgeAngle.size()))
    return nan;
  auto e = mesh.edge_handle(edge);
  int f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)).idx();
  int f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
  if (f0 < 0 || f1 < 0) return nan;
  if (fromFace == f0) return edgeAngle[edge];
  if (fromFace == f1) return -edgeAngle[edge];
  return nan;
}

GeometryResult computeGeometry(const Mesh& mesh, const GeometryOptions& options) {
  GeometryResult result;
  try {
    result.status = checkMesh(mesh);
    if (!result.status.ok()) return result;
    if (!(options.feature_angle_deg >= 0 && options.feature_angle_deg <= 180) ||
        !(options.corner_angle_deg >= 0 && options.corner_angle_deg <= 180)) {
      result.status = Status::invalid("computeGeometry: feature_angle_deg and corner_angle_deg must be in [0, 180]");
      return result;
    }
    Geometry& g = result.geometry;
    const std::size_t nF = mesh.n_faces(), nE = mesh.n_edges(), nV = mesh.n_vertices(), nH = mesh.n_halfedges();
    const double nan = std::numeric_limits<double>::quiet_NaN();

    // ---------------------------------------------------------------- per face
    g.area.assign(nF, 0);
    g.normal.assign(nF, Vec3::Zero());
    g.e1.assign(nF, Vec3::Zero());
    g.e2.assign(nF, Vec3::Zero());
    g.centroid.assign(nF, Vec3::Zero());
    g.cornerUV.assign(nF, {Vec2::Zero(), Vec2::Zero(), Vec2::Zero()});
    g.cornerAngle.assign(nH, nan);
    for (auto f : mesh.faces()) {
      const int t = f.idx();
      auto h0 = mesh.halfedge_handle(f);
      auto h1 = mesh.next_halfedge_handle(h0);
      auto h2 = mesh.next_halfedge_handle(h1);
      const Vec3 p0 = vertexPosition(mesh, mesh.from_vertex_handle(h0));
      const Vec3 p1 = vertexPosition(mesh, mesh.to_vertex_handle(h0));
      const Vec3 p2 = vertexPosition(mesh, mesh.to_vertex_handle(h1));
      const Vec3 a = p1 - p0, b = p2 - p1, c = p0 - p2;  // edge vectors of h0, h1, h2
      // Twice the area vector from the two shortest edges (least cancellation).
      const double la = a.squaredNorm(), lb = b.squaredNorm(), lc = c.squaredNorm();
      Vec3 n2;
      if (la >= lb && la >= lc) n2 = b.cross(c);
      else if (lb >= la && lb >= lc) n2 = c.cross(a);
      else n2 = a.cross(b);
      const double twiceArea = n2.norm();
      if (!(twiceArea > 0) || !(std::sqrt(la) > 0)) {
        result.status = Status::invalid("computeGeometry: face " + std::to_string(t) + " has zero area");
        return result;
      }
      const Vec3 n = n2 / twiceArea;
      const Vec3 e1 = a.normalized();
      const Vec3 e2 = n.cross(e1);
      g.area[t] = 0.5 * twiceArea;
      g.normal[t] = n;
      g.e1[t] = e1;
      g.e2[t] = e2;
      g.centroid[t] = (p0 + p1 + p2) / 3.0;
      const Vec3 q = p2 - p0;
      g.cornerUV[t] = {Vec2(0, 0), Vec2(a.norm(), 0), Vec2(q.dot(e1), q.dot(e2))};
      // Interior angle at from(h): between the outgoing edge and the reversed incoming edge.
      g.cornerAngle[h0.idx()] = angleBetween(a, -c);
      g.cornerAngle[h1.idx()] = angleBetween(b, -a);
      g.cornerAngle[h2.idx()] = angleBetween(c, -b);
      g.totalArea += g.area[t];
    }

    // ---------------------------------------------------------------- per edge
    g.thetaBar.assign(nE, 0);
    g.dihedral.assign(nE, 0);
    g.length.assign(nE, 0);
    g.dualLength.assign(nE, 0);
    g.boundary.assign(nE, false);
    g.feature.assign(nE, false);
    double lengthSum = 0;
    for (auto e : mesh.edges()) {
      const int i = e.idx();
      auto h0 = mesh.halfedge_handle(e, 0);
      const Vec3 pa = vertexPosition(mesh, mesh.from_vertex_handle(h0));
      const Vec3 pb = vertexPosition(mesh, mesh.to_vertex_handle(h0));
      const Vec3 d = pb - pa;
      g.length[i] = d.norm();
      lengthSum += g.length[i];
      g.boundary[i] = mesh.is_boundary(e);
      if (g.boundary[i]) continue;
      const int f0 = mesh.face_handle(h0).idx();
      const int f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
      // The shared edge keeps its direction under the hinge map, so the rotation from B̄_f0 to B̄_f1
      // is the difference of its angles in the two frames.
      const double a0 = std::atan2(d.dot(g.e2[f0]), d.dot(g.e1[f0]));
      const double a1 = std::atan2(d.dot(g.e2[f1]), d.dot(g.e1[f1]));
      g.thetaBar[i] = wrapAngle(a1 - a0);
      const Vec3 dh = d / g.length[i];
      g.dihedral[i] = std::atan2(g.normal[f0].cross(g.normal[f1]).dot(dh), g.normal[f0].dot(g.normal[f1]));
      const Vec3 m = 0.5 * (pa + pb);
      g.dualLength[i] = (g.centroid[f0] - m).norm() + (m - g.centroid[f1]).norm();
    }
    g.meanEdgeLength = nE ? lengthSum / static_cast<double>(nE) : 0;

    // ---------------------------------------------------------------- per vertex
    g.angleDefect.assign(nV, 0);
    g.boundaryVertex.assign(nV, false);
    VertexData<double> angleSum(nV, 0);
    for (auto h : mesh.halfedges())
      if (!mesh.is_boundary(h)) angleSum[mesh.from_vertex_handle(h).idx()] += g.cornerAngle[h.idx()];
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (auto v : mesh.vertices()) {
      const int i = v.idx();
      // An isolated vertex (no faces; the loader never leaves one) counts as a closed point, χ = 1.
      const bool isolated = !mesh.halfedge_handle(v).is_valid();
      g.boundaryVertex[i] = !isolated && mesh.is_boundary(v);
      g.angleDefect[i] = (g.boundaryVertex[i] ? kPi : 2 * kPi) - angleSum[i];
      g.angleDefectSum += g.angleDefect[i];
      const Vec3 p = vertexPosition(mesh, v);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    g.bboxDiagonal = nV ? (hi - lo).norm() : 0;

    // ---------------------------------------------------------------- features, curvature
    FeatureCurvesResult fc = computeFeatureCurves(mesh, g, options);
    if (!fc.status.ok()) {
      result.status = fc.status;
      return result;
    }
    g.feature = std::move(fc.feature);
    g.corner = std::move(fc.corner);
    g.curveKappa = std::move(fc.curveKappa);
    g.curves = std::move(fc.curves);

    if (options.curvature_tensor) {
      CurvatureTensorOptions cto;
      cto.radius = options.curvature_radius_rel * g.bboxDiagonal;
      CurvatureTensorResult ct = computeCurvatureTensor(mesh, g, cto);
      if (!ct.status.ok()) {
        result.status = ct.status;
        return result;
      }
      g.curvature = std::move(ct.curvature);
    }
  } catch (const std::exception& e) {
    result.status = Status::internal(std::string("computeGeometry: ") + e.what());
  } catch (...) {
    result.status = Status::internal("computeGeometry: unknown exception");
  }
  return result;
}

}  // namespace mf
