// computeFeatureCurves: see feature_curves.h for the discretization.
#include "core/geometry/feature_curves.h"

#include <algorithm>
#include <exception>
#include <limits>
#include <numeric>
#include <string>

namespace mf {

namespace {

// π − Σ corner angles at v = to(hIn) of the faces swept counter-clockwise from hOut to
// opposite(hIn): the curve's turning on its left side (the side of face(hIn) and face(hOut)).
// NaN when the sweep meets a hole (cannot happen for the interior side of a boundary curve or
// either side of a feature curve) or does not close within the vertex valence.
double leftTurning(const Mesh& mesh, const Geometry& geometry, Mesh::HalfedgeHandle hIn, Mesh::HalfedgeHandle hOut) {
  const auto stop = mesh.opposite_halfedge_handle(hIn);
  const std::size_t maxSteps = mesh.valence(mesh.to_vertex_handle(hIn)) + 1;
  double sum = 0;
  auto g = hOut;
  for (std::size_t step = 0; step < maxSteps; ++step) {
    if (g == stop) return kPi - sum;
    if (mesh.is_boundary(g)) return std::numeric_limits<double>::quiet_NaN();
    sum += geometry.cornerAngle[g.idx()];
    g = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(g));  // next outgoing, counter-clockwise
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

FeatureCurvesResult computeFeatureCurves(const Mesh& mesh, const Geometry& geometry, const GeometryOptions& options) {
  FeatureCurvesResult r;
  try {
    const std::size_t nE = mesh.n_edges(), nV = mesh.n_vertices(), nH = mesh.n_halfedges();
    if (geometry.dihedral.size() != nE || geometry.boundary.size() != nE || geometry.length.size() != nE ||
        geometry.cornerAngle.size() != nH) {
      r.status = Status::internal("computeFeatureCurves: geometry does not match the mesh");
      return r;
    }
    if (!(options.feature_min_length_rel >= 0 && options.feature_min_length_rel <= 1)) {
      r.status = Status::invalid("computeFeatureCurves: feature_min_length_rel must be in [0, 1], got " +
                                 std::to_string(options.feature_min_length_rel));
      return r;
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double featureAngle = options.feature_angle_deg * kPi / 180;
    const double cornerAngle = options.corner_angle_deg * kPi / 180;

    r.feature.assign(nE, false);
    EdgeData<bool> onCurve(nE, false);
    for (auto e : mesh.edges()) {
      const int i = e.idx();
      if (!geometry.boundary[i] && options.detect_features && std::abs(geometry.dihedral[i]) > featureAngle)
        r.feature[i] = true;
    }

    // Short chains: a connected set of feature edges (sharing vertices; boundary edges take no part)
    // whose total length is below feature_min_length_rel · bboxDiagonal is not a feature.
    if (options.feature_min_length_rel > 0) {
      const double minLength = options.feature_min_length_rel * geometry.bboxDiagonal;
      std::vector<int> parent(nV);
      std::iota(parent.begin(), parent.end(), 0);
      auto root = [&](int v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
      };
      for (auto e : mesh.edges())
        if (r.feature[e.idx()]) {
          const auto h = mesh.halfedge_handle(e, 0);
          const int a = root(mesh.from_vertex_handle(h).idx()), b = root(mesh.to_vertex_handle(h).idx());
          if (a != b) parent[a] = b;
        }
      std::vector<double> chainLength(nV, 0);
      for (auto e : mesh.edges())
        if (r.feature[e.idx()]) chainLength[root(mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx())] += geometry.length[e.idx()];
      for (auto e : mesh.edges())
        if (r.feature[e.idx()] && chainLength[root(mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx())] < minLength)
          r.feature[e.idx()] = false;
    }
    for (auto e : mesh.edges()) {
      const int i = e.idx();
      onCurve[i] = geometry.boundary[i] || r.feature[i];
    }

    // Corners: a number ≠ 2 of curve edges, or a turn sharper than corner_angle_deg.
    r.corner.assign(nV, false);
    for (auto v : mesh.vertices()) {
      std::vector<Mesh::HalfedgeHandle> out;
      for (auto h : mesh.voh_range(v))
        if (onCurve[mesh.edge_handle(h).idx()]) out.push_back(h);
      if (out.empty()) continue;
      if (out.size() != 2) {
        r.corner[v.idx()] = true;
        continue;
      }
      const Vec3 p = vertexPosition(mesh, v);
      const Vec3 ua = vertexPosition(mesh, mesh.to_vertex_handle(out[0])) - p;
      const Vec3 ub = vertexPosition(mesh, mesh.to_vertex_handle(out[1])) - p;
      const double turn = kPi - std::atan2(ua.cross(ub).norm(), ua.dot(ub));
      if (turn > cornerAngle) r.corner[v.idx()] = true;
    }

    // The other curve edge at a non-corner vertex v, leaving v (v has exactly two).
    auto continueFrom = [&](Mesh::VertexHandle v, Mesh::EdgeHandle arrivedBy) -> Mesh::HalfedgeHandle {
      for (auto h : mesh.voh_range(v)) {
        Mesh::EdgeHandle e = mesh.edge_handle(h);
        if (e != arrivedBy && onCurve[e.idx()]) return h;
      }
      return Mesh::HalfedgeHandle();
    };

    // Chains: from every corner along every unvisited curve edge, then the corner-free loops.
    std::vector<bool> visited(nE, false);
    auto walk = [&](Mesh::HalfedgeHandle start, bool loop) {
      FeatureCurve c;
      c.boundary = geometry.boundary[mesh.edge_handle(start).idx()];
      const auto startVertex = mesh.from_vertex_handle(start);
      auto h = start;
      for (std::size_t guard = 0; guard <= nE; ++guard) {
        auto e = mesh.edge_handle(h);
        visited[e.idx()] = true;
        c.halfedges.push_back(h.idx());
        auto w = mesh.to_vertex_handle(h);
        if (r.corner[w.idx()] || (loop && w == startVertex)) break;
        h = continueFrom(w, e);
        if (!h.is_valid() || visited[mesh.edge_handle(h).idx()]) break;
      }
      c.closed = loop && mesh.to_vertex_handle(mesh.halfedge_handle(c.halfedges.back())) == startVertex;
      // Boundary curves use the interior halfedges (surface on the left).
      if (c.boundary && mesh.is_boundary(mesh.halfedge_handle(c.halfedges.front()))) {
        std::reverse(c.halfedges.begin(), c.halfedges.end());
        for (int& hi : c.halfedges) hi = mesh.opposite_halfedge_handle(mesh.halfedge_handle(hi)).idx();
      }
      r.curves.push_back(std::move(c));
    };
    for (auto v : mesh.vertices()) {
      if (!r.corner[v.idx()]) continue;
      for (auto h : mesh.voh_range(v)) {
        const int e = mesh.edge_handle(h).idx();
        if (onCurve[e] && !visited[e]) walk(h, false);
      }
    }
    for (auto e : mesh.edges()) {
      if (!onCurve[e.idx()] || visited[e.idx()]) continue;
      walk(mesh.halfedge_handle(e, 0), true);
    }

    // Geodesic curvature per curve halfedge, both sides.
    r.curveKappa.assign(nH, nan);
    for (const FeatureCurve& c : r.curves) {
      const std::size_t n = c.halfedges.size();
      // kappaLeft[i], kappaRight[i]: at the vertex between halfedges i and i+1 (cyclic when closed).
      std::vector<double> kappaLeft(n, nan), kappaRight(n, nan);
      const std::size_t nJoints = c.closed ? n : (n > 0 ? n - 1 : 0);
      for (std::size_t i = 0; i < nJoints; ++i) {
        auto hIn = mesh.halfedge_handle(c.halfedges[i]);
        auto hOut = mesh.halfedge_handle(c.halfedges[(i + 1) % n]);
        const double meanLength =
            0.5 * (geometry.length[mesh.edge_handle(hIn).idx()] + geometry.length[mesh.edge_handle(hOut).idx()]);
        if (!(meanLength > 0)) continue;
        if (!mesh.is_boundary(hIn))
          kappaLeft[i] = leftTurning(mesh, geometry, hIn, hOut) / meanLength;
        auto oIn = mesh.opposite_halfedge_handle(hOut), oOut = mesh.opposite_halfedge_handle(hIn);
        if (!mesh.is_boundary(oIn) && !mesh.is_boundary(oOut))
          kappaRight[i] = leftTurning(mesh, geometry, oIn, oOut) / meanLength;
      }
      auto meanOf = [](double a, double b) {
        if (std::isnan(a) && std::isnan(b)) return 0.0;  // both ends at corners: no information
        if (std::isnan(a)) return b;
        if (std::isnan(b)) return a;
        return 0.5 * (a + b);
      };
      for (std::size_t i = 0; i < n; ++i) {
        // Halfedge i runs from joint i-1 to joint i.
        const double lStart = (i > 0) ? kappaLeft[i - 1] : (c.closed ? kappaLeft[n - 1] : nan);
        const double rStart = (i > 0) ? kappaRight[i - 1] : (c.closed ? kappaRight[n - 1] : nan);
        auto h = mesh.halfedge_handle(c.halfedges[i]);
        if (!mesh.is_boundary(h)) r.curveKappa[h.idx()] = meanOf(lStart, kappaLeft[i]);
        auto o = mesh.opposite_halfedge_handle(h);
        if (!mesh.is_boundary(o)) r.curveKappa[o.idx()] = meanOf(rStart, kappaRight[i]);
      }
    }
  } catch (const std::exception& e) {
    r.status = Status::internal(std::string("computeFeatureCurves: ") + e.what());
  }
  return r;
}

}  // namespace mf
