#include "core/quads/snap_to_curves.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "core/quads/curve_coverage.h"
#include "core/quads/quad_quality.h"

namespace mf {

namespace {

// The quad mesh's adjacency: per vertex its quads and its neighbours along quad edges, and whether
// it is on the quad mesh's boundary (an edge of one quad).
struct QuadAdjacency {
  std::vector<std::vector<int>> quadsAt, neighbours;
  std::vector<char> boundary;

  explicit QuadAdjacency(const QuadMesh& q)
      : quadsAt(q.positions.size()), neighbours(q.positions.size()), boundary(q.positions.size(), 0) {
    std::unordered_map<std::uint64_t, int> uses;
    for (int i = 0; i < static_cast<int>(q.quads.size()); ++i)
      for (int k = 0; k < 4; ++k) {
        const int a = q.quads[i][k], b = q.quads[i][(k + 1) % 4];
        quadsAt[a].push_back(i);
        if (uses[quadEdgeKey(a, b)]++ == 0) {
          neighbours[a].push_back(b);
          neighbours[b].push_back(a);
        }
      }
    for (const auto& [key, n] : uses)
      if (n == 1) boundary[key >> 32] = boundary[key & 0xffffffffu] = 1;
  }
};

double meanEdgeLength(const QuadMesh& q, const QuadAdjacency& adj, int v) {
  double sum = 0;
  for (int u : adj.neighbours[v]) sum += (q.positions[u] - q.positions[v]).norm();
  return adj.neighbours[v].empty() ? 0.0 : sum / adj.neighbours[v].size();
}

// A stretch of one curve as a polyline, by arc parameter (edge index + fraction along it).
struct Stretch {
  const Mesh& mesh;
  const FeatureCurve& curve;
  std::vector<double> arcs;  // the polyline's points: the stretch's ends and the curve vertices between
  std::vector<Vec3> points;
  std::vector<double> length;  // cumulative, per point

  Stretch(const Mesh& m, const FeatureCurve& c, double from, double to) : mesh(m), curve(c) {
    add(from);
    for (double j = std::floor(from) + 1; j < to; ++j) add(j);
    add(to);
  }
  int n() const { return static_cast<int>(curve.halfedges.size()); }
  // The curve halfedge the arc parameter lies on, and the fraction along it.
  std::pair<Mesh::HalfedgeHandle, double> at(double s) const {
    int i = static_cast<int>(std::floor(s));
    double t = s - i;
    if (!curve.closed && i >= n()) i = n() - 1, t = 1;
    if (i < 0) i = 0, t = 0;
    return {Mesh::HalfedgeHandle(curve.halfedges[i % n()]), t};
  }
  Vec3 point(double s) const {
    const auto [h, t] = at(s);
    return (1 - t) * vertexPosition(mesh, mesh.from_vertex_handle(h)) + t * vertexPosition(mesh, mesh.to_vertex_handle(h));
  }
  void add(double s) {
    const Vec3 p = point(s);
    length.push_back(points.empty() ? 0.0 : length.back() + (p - points.back()).norm());
    arcs.push_back(s);
    points.push_back(p);
  }
  // The arc parameter of the polyline's point closest to p.
  double closestArc(const Vec3& p) const {
    double best = std::numeric_limits<double>::infinity(), s = arcs.front();
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const Vec3 a = points[i], e = points[i + 1] - a;
      const double l2 = e.squaredNorm();
      const double t = l2 > 0 ? std::clamp((p - a).dot(e) / l2, 0.0, 1.0) : 0.0;
      const double d = (a + t * e - p).squaredNorm();
      if (d < best) best = d, s = arcs[i] + t * (arcs[i + 1] - arcs[i]);
    }
    return s;
  }
  double distance(const Vec3& p) const { return (point(closestArc(p)) - p).norm(); }
  // Length and arc parameter along the polyline, one from the other (each of its segments lies on
  // one curve edge, where the arc parameter grows linearly with length).
  double lengthAtArc(double s) const { return piecewiseLinear(arcs, length, s); }
  double arcAtLength(double l) const { return piecewiseLinear(length, arcs, l); }

 private:
  // y at x on the polyline through (xs[i], ys[i]), xs increasing; clamped at both ends.
  static double piecewiseLinear(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
    for (std::size_t i = 0; i + 1 < xs.size(); ++i)
      if (x <= xs[i + 1] || i + 2 == xs.size()) {
        const double span = xs[i + 1] - xs[i];
        const double t = span > 0 ? std::clamp((x - xs[i]) / span, 0.0, 1.0) : 0.0;
        return ys[i] + t * (ys[i + 1] - ys[i]);
      }
    return ys.back();
  }
};

// Two points closer than this × the bbox diagonal are one (a vertex moved onto a curve end is exactly there).
constexpr double kSamePoint = 1e-9;

class Snapper {
 public:
  Snapper(const Mesh& mesh, const Geometry& geometry, QuadMesh& quads, const SnapToCurvesOptions& options)
      : mesh_(mesh), geometry_(geometry), q_(quads), options_(options), adj_(quads), pinned_(quads.positions.size(), 0) {}

  SnapToCurvesResult result;

  // One round over the gaps; true when a path was moved onto a curve.
  bool round(const CurveCoverage& coverage) {
    onCurve_ = coverage.quadVertexOnCurve;
    bool any = false;
    // Boundary corners first, the nearest quad vertex first: of the two beside a corner, the nearer
    // slides onto it and the farther then finds it taken.
    std::vector<std::pair<double, const CurveGapStretch*>> onBoundary;  // (length, stretch)
    for (const CurveGapStretch& s : coverage.stretches)
      if (geometry_.curves[s.curve].boundary)
        onBoundary.push_back({Stretch(mesh_, geometry_.curves[s.curve], s.fromArc, s.toArc).length.back(), &s});
    std::sort(onBoundary.begin(), onBoundary.end(),
              [](const auto& a, const auto& b) { return std::tie(a.first, a.second->curve) < std::tie(b.first, b.second->curve); });
    for (const auto& [length, s] : onBoundary)
      if (slideOntoCorner(*s)) any = true;
    for (const CurveGapStretch& s : coverage.stretches) {
      if (geometry_.curves[s.curve].boundary) continue;
      if (snap(s)) any = true;
    }
    return any;
  }

 private:
  bool movable(int v) const { return !onCurve_[v] && !adj_.boundary[v] && !pinned_[v] && !adj_.quadsAt[v].empty(); }

  // The movable quad vertex nearest p (-1: none).
  int nearestMovable(const Vec3& p) const {
    int best = -1;
    double bestD = std::numeric_limits<double>::infinity();
    for (int v = 0; v < static_cast<int>(q_.positions.size()); ++v) {
      if (!movable(v)) continue;
      const double d = (q_.positions[v] - p).squaredNorm();
      if (d < bestD) bestD = d, best = v;
    }
    return best;
  }

  // The input face a point on this curve halfedge is given: the vertex's own source face when it is
  // one of the edge's two faces, else the halfedge's face.
  int faceBeside(Mesh::HalfedgeHandle h, int current) const {
    const auto f0 = mesh_.face_handle(h), f1 = mesh_.face_handle(mesh_.opposite_halfedge_handle(h));
    if (f1.is_valid() && f1.idx() == current) return current;
    return f0.is_valid() ? f0.idx() : f1.idx();
  }

  // Whether a→v→b runs along two edges of one quad (a and b are v's two neighbours in it): a path
  // turning there would flatten that quad onto the curve.
  bool turns(int a, int v, int b) const {
    for (int quad : adj_.quadsAt[v]) {
      const auto& f = q_.quads[quad];
      const int k = static_cast<int>(std::find(f.begin(), f.end(), v) - f.begin());
      const int next = f[(k + 1) % 4], before = f[(k + 3) % 4];
      if ((next == a && before == b) || (next == b && before == a)) return true;
    }
    return false;
  }

  // A boundary stretch from a quad vertex to a corner with none (the quads cut across the corner):
  // that quad vertex, when it is within end_cells cells of the corner along the boundary and at no
  // other corner, slides along the boundary onto it, if the check of step 4 allows.
  bool slideOntoCorner(const CurveGapStretch& gs) {
    const FeatureCurve& curve = geometry_.curves[gs.curve];
    const bool toCorner = gs.anchoredTo && gs.quadTo < 0 && gs.quadFrom >= 0;
    const bool fromCorner = gs.anchoredFrom && gs.quadFrom < 0 && gs.quadTo >= 0;
    if (toCorner == fromCorner) return false;
    const Stretch line(mesh_, curve, gs.fromArc, gs.toArc);
    const int v = toCorner ? gs.quadFrom : gs.quadTo;
    const Vec3 corner = toCorner ? line.points.back() : line.points.front();
    if (pinnedAt(corner) >= 0 || pinned_[v] || !adj_.boundary[v]) return false;  // taken by the vertex on its other side
    for (double end : {0.0, static_cast<double>(curve.halfedges.size())})
      if ((q_.positions[v] - line.point(end)).norm() <= kSamePoint * geometry_.bboxDiagonal) return false;  // at a corner of its own
    const double cell = meanEdgeLength(q_, adj_, v);
    if (!(cell > 0) || line.length.back() > options_.end_cells * cell) return false;
    const int face = faceBeside(line.at(toCorner ? line.arcs.back() : line.arcs.front()).first, q_.sourceFace[v]);
    return moveChecked({v}, {v}, {corner}, {face}, cell);
  }

  bool snap(const CurveGapStretch& gs) {
    const FeatureCurve& curve = geometry_.curves[gs.curve];
    const Stretch line(mesh_, curve, gs.fromArc, gs.toArc);
    if (line.length.back() <= 0) return false;
    // 1. The ends: on the curve already (a quad vertex the coverage found there, or one an earlier
    // stretch of this round moved onto this curve end), or moved onto it.
    int from = gs.quadFrom, to = gs.quadTo;
    bool fromFixed = from >= 0, toFixed = to >= 0;
    double cell = 0;
    int cells = 0;
    for (int v : {from, to})
      if (v >= 0) cell += meanEdgeLength(q_, adj_, v), ++cells;
    auto endVertex = [&](const Vec3& p, bool& fixed) {
      if (const int w = pinnedAt(p); w >= 0) return fixed = true, w;
      const int v = nearestMovable(p);
      if (v < 0) return -1;
      const double c = cells ? cell / cells : meanEdgeLength(q_, adj_, v);
      return (q_.positions[v] - p).norm() <= options_.end_cells * c ? v : -1;
    };
    // A dangling end (a crease fading out, no grid point needed there) takes the nearest vertex too,
    // placed where it is closest to the curve rather than on the end.
    const bool fromDangling = from < 0 && !gs.anchoredFrom, toDangling = to < 0 && !gs.anchoredTo;
    if (from < 0) from = endVertex(line.points.front(), fromFixed);
    if (to < 0) to = endVertex(line.points.back(), toFixed);
    if (from < 0 || to < 0 || from == to) return false;
    if (!cells) cell = meanEdgeLength(q_, adj_, from) + meanEdgeLength(q_, adj_, to), cells = 2;
    cell /= cells;
    if (!(cell > 0)) return false;

    // 2. The path: Dijkstra inside the corridor, over directed quad edges (a state is the edge the
    // path came in by), never turning inside a quad. Where the goal is out of reach (the curve
    // drifts off the grid line: a staircase), the vertex reached farthest along the stretch.
    const double corridor = options_.corridor_cells * cell;
    std::unordered_map<int, double> dist, arcOf;
    auto distanceOf = [&](int v) {
      auto it = dist.find(v);
      return it != dist.end() ? it->second : dist[v] = line.distance(q_.positions[v]);
    };
    auto closestArc = [&](int v) {
      auto it = arcOf.find(v);
      return it != arcOf.end() ? it->second : arcOf[v] = line.closestArc(q_.positions[v]);
    };
    // The farthest vertex stays half a cell short of `limit` (an arc): a vertex placed where another
    // on the curve is would flatten the quad between them.
    auto search = [&](int start, int goal, double towards, double limit, bool& reached) {
      auto state = [](int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); };
      auto headOf = [](std::uint64_t st) { return static_cast<int>(st & 0xffffffffu); };
      std::unordered_map<std::uint64_t, double> cost;
      std::unordered_map<std::uint64_t, std::uint64_t> prev;
      using Item = std::pair<double, std::uint64_t>;
      std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
      const std::uint64_t first = state(start, start);
      cost[first] = 0;
      open.push({0, first});
      std::uint64_t end = first;
      double farthest = towards * closestArc(start);
      reached = false;
      while (!open.empty()) {
        const auto [c, here] = open.top();
        open.pop();
        if (c > cost[here]) continue;
        const int before = static_cast<int>(here >> 32), v = headOf(here);
        if (v == goal) {
          end = here, reached = true;
          break;
        }
        if (v != start && towards * closestArc(v) > farthest &&
            towards * (line.lengthAtArc(limit) - line.lengthAtArc(closestArc(v))) >= 0.5 * cell)
          farthest = towards * closestArc(v), end = here;
        for (int u : adj_.neighbours[v]) {
          if (u != goal && (!movable(u) || distanceOf(u) > corridor)) continue;
          if (v == from && u == to && fromFixed && toFixed) continue;  // that edge is the gap itself
          if (here != first && (u == before || turns(before, v, u))) continue;
          const double len = (q_.positions[u] - q_.positions[v]).norm();
          const double w = c + len * (1 + 0.5 * (distanceOf(u) + distanceOf(v)) / cell);
          const std::uint64_t next = state(v, u);
          auto it = cost.find(next);
          if (it == cost.end() || w < it->second) {
            cost[next] = w;
            prev[next] = here;
            open.push({w, next});
          }
        }
      }
      std::vector<int> path;
      for (std::uint64_t st = end;; st = prev[st]) {
        path.push_back(headOf(st));
        if (st == first) break;
      }
      std::reverse(path.begin(), path.end());
      return path;
    };
    constexpr double kFree = std::numeric_limits<double>::quiet_NaN();  // an end placed where it is closest
    const double fromEnd = fromDangling && !fromFixed ? kFree : line.arcs.front();
    const double toEnd = toDangling && !toFixed ? kFree : line.arcs.back();
    bool reached = false;
    std::vector<int> path = search(from, to, 1, line.arcs.back(), reached);
    if (reached) return place(line, path, fromFixed, toFixed, fromEnd, toEnd, cell);
    // 3'. Part of it from each end (a staircase: the grid line along the curve up to the step, the
    // step left as a short gap), when the line reaches at least a cell along the stretch.
    auto farEnough = [&](const std::vector<int>& p) {
      return p.size() >= 2 && std::abs(line.lengthAtArc(closestArc(p.back())) - line.lengthAtArc(closestArc(p.front()))) >= cell;
    };
    const bool forward = farEnough(path) && place(line, path, fromFixed, false, fromEnd, kFree, cell);
    path = search(to, from, -1, forward ? line.closestArc(q_.positions[path.back()]) : line.arcs.front(), reached);
    std::reverse(path.begin(), path.end());
    const bool backward = !reached && farEnough(path) && place(line, path, false, toFixed, kFree, toEnd, cell);
    return forward || backward;
  }

  // 3. The move of a path (from the stretch's start side to its end side). Each inner vertex goes to
  // its closest point on the stretch (the grid line moves sideways onto the curve) when those points
  // follow each other along it in the path's order; else, when both ends have their place on the
  // curve, to the same fraction of the stretch's length as of the path's. An end on the curve
  // already stays; an end at kFree (NaN) goes to its closest point too.
  // 4. The check (moveChecked); false, moving nothing, when it fails.
  bool place(const Stretch& line, const std::vector<int>& path, bool firstOnCurve, bool lastOnCurve, double firstArc,
             double lastArc, double cell) {
    if (path.size() < 2) return false;
    {  // a path through a vertex twice (by two directions) has no place for it on the curve
      std::vector<int> sortedPath = path;
      std::sort(sortedPath.begin(), sortedPath.end());
      if (std::adjacent_find(sortedPath.begin(), sortedPath.end()) != sortedPath.end()) return false;
    }
    const bool endsFixed = !std::isnan(firstArc) && !std::isnan(lastArc);
    std::vector<double> arc(path.size());
    for (std::size_t i = 0; i < path.size(); ++i) arc[i] = line.closestArc(q_.positions[path[i]]);
    if (!std::isnan(firstArc)) arc.front() = firstArc;
    if (!std::isnan(lastArc)) arc.back() = lastArc;
    bool ordered = true;
    for (std::size_t i = 1; i < path.size(); ++i) ordered = ordered && arc[i] > arc[i - 1];
    if (!ordered) {
      if (!endsFixed) return false;
      std::vector<double> along(path.size(), 0.0);
      for (std::size_t i = 1; i < path.size(); ++i)
        along[i] = along[i - 1] + (q_.positions[path[i]] - q_.positions[path[i - 1]]).norm();
      if (!(along.back() > 0)) return false;
      const double l0 = line.lengthAtArc(arc.front()), l1 = line.lengthAtArc(arc.back());
      for (std::size_t i = 1; i + 1 < path.size(); ++i) arc[i] = line.arcAtLength(l0 + (l1 - l0) * along[i] / along.back());
    }
    std::vector<int> moved, faces;
    std::vector<Vec3> to;
    for (std::size_t i = 0; i < path.size(); ++i) {
      if ((i == 0 && firstOnCurve) || (i + 1 == path.size() && lastOnCurve)) continue;  // already on the curve
      moved.push_back(path[i]);
      to.push_back(line.point(arc[i]));
      faces.push_back(faceBeside(line.at(arc[i]).first, q_.sourceFace[path[i]]));
    }
    return moveChecked(path, moved, to, faces, cell);
  }

  // 4. The check, and the move it guards: the vertices `moved` go to `to` (input faces `faces`); kept
  // when every quad at them keeps a scaled Jacobian of at least min_scaled_jacobian, or of the lowest
  // among the quads at `around` before if that was lower; else undone. Kept: `around` is pinned and
  // the stretch counted, with its vertices and its largest move in cells of `cell`.
  bool moveChecked(const std::vector<int>& around, const std::vector<int>& moved, const std::vector<Vec3>& to,
                   const std::vector<int>& faces, double cell) {
    if (moved.empty()) return false;
    double lowestBefore = 1;
    for (int v : around)
      for (int quad : adj_.quadsAt[v]) lowestBefore = std::min(lowestBefore, quadMinScaledJacobian(geometry_, q_, quad));
    std::vector<std::pair<Vec3, int>> old;
    double maxMove = 0;
    for (std::size_t i = 0; i < moved.size(); ++i) {
      const int v = moved[i];
      old.push_back({q_.positions[v], q_.sourceFace[v]});
      maxMove = std::max(maxMove, (to[i] - q_.positions[v]).norm());
      q_.positions[v] = to[i];
      q_.sourceFace[v] = faces[i];
    }
    bool ok = true;
    for (int v : moved)
      for (int quad : adj_.quadsAt[v])
        ok = ok && quadMinScaledJacobian(geometry_, q_, quad) >= std::min(options_.min_scaled_jacobian, lowestBefore);
    if (!ok) {
      for (std::size_t i = 0; i < moved.size(); ++i) q_.positions[moved[i]] = old[i].first, q_.sourceFace[moved[i]] = old[i].second;
      return false;
    }
    for (int v : around)
      if (!pinned_[v]) pinned_[v] = 1, pinnedList_.push_back(v);
    ++result.stretches;
    result.vertices += moved.size();
    result.maxMoveCells = std::max(result.maxMoveCells, maxMove / cell);
    return true;
  }

  // The vertex pinned at p (an earlier move put it there), or -1.
  int pinnedAt(const Vec3& p) const {
    for (int v : pinnedList_)
      if ((q_.positions[v] - p).norm() <= kSamePoint * geometry_.bboxDiagonal) return v;
    return -1;
  }

  const Mesh& mesh_;
  const Geometry& geometry_;
  QuadMesh& q_;
  const SnapToCurvesOptions& options_;
  QuadAdjacency adj_;
  std::vector<char> pinned_, onCurve_;
  std::vector<int> pinnedList_;  // the pinned vertices, in the order pinned
};

}  // namespace

SnapToCurvesResult snapQuadsToCurves(const Mesh& mesh, const Geometry& geometry, QuadMesh& quads,
                                     const std::vector<char>& curveEdgeState, CurveCoverage& coverage,
                                     const SnapToCurvesOptions& options) {
  coverage = measureCurveCoverage(mesh, geometry, quads, curveEdgeState);
  if (coverage.stretches.empty() || quads.sourceFace.size() != quads.positions.size()) return {};
  Snapper snapper(mesh, geometry, quads, options);
  for (int r = 0; r < options.rounds && !coverage.stretches.empty(); ++r) {
    if (!snapper.round(coverage)) break;
    coverage = measureCurveCoverage(mesh, geometry, quads, curveEdgeState);
  }
  return snapper.result;
}

}  // namespace mf
