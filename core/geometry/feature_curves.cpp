// computeFeatureCurves: see feature_curves.h for the discretization.
#include "core/geometry/feature_curves.h"

#include <algorithm>
#include <array>
#include <exception>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>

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

// The turn of a path that arrives at v along the edge to v + ua and leaves along the edge to
// v + ub: π − (angle between ua and ub); 0 when it goes straight on.
double pathTurn(const Vec3& ua, const Vec3& ub) { return kPi - std::atan2(ua.cross(ub).norm(), ua.dot(ub)); }

// The sharp edges alone (boundary edges take no part) split into chains at their corners: a vertex
// with a number ≠ 2 of `feature` edges, or whose two turn by more than cornerAngle. A chain runs
// from a corner to a corner (possibly the same); one without corner is a loop (from = to = -1).
// chainOf: per edge its chain (-1 off the sharp edges).
struct SharpChain {
  std::vector<Mesh::HalfedgeHandle> halfedges;
  int from = -1, to = -1;
};
struct SharpChains {
  std::vector<SharpChain> chains;
  std::vector<int> chainOf;
};

SharpChains featureChains(const Mesh& mesh, const EdgeData<bool>& feature, double cornerAngle) {
  const std::size_t nE = mesh.n_edges();
  std::vector<int> degree(mesh.n_vertices(), 0);
  for (auto e : mesh.edges())
    if (feature[e.idx()]) {
      const auto h = mesh.halfedge_handle(e, 0);
      ++degree[mesh.from_vertex_handle(h).idx()];
      ++degree[mesh.to_vertex_handle(h).idx()];
    }
  std::vector<bool> corner(mesh.n_vertices(), false);
  for (auto v : mesh.vertices()) {
    const int i = v.idx();
    if (degree[i] == 0) continue;
    corner[i] = degree[i] != 2;
    if (corner[i]) continue;
    std::array<Vec3, 2> u;
    int k = 0;
    for (auto h : mesh.voh_range(v))
      if (feature[mesh.edge_handle(h).idx()] && k < 2)
        u[k++] = vertexPosition(mesh, mesh.to_vertex_handle(h)) - vertexPosition(mesh, v);
    corner[i] = pathTurn(u[0], u[1]) > cornerAngle;
  }
  SharpChains r;
  r.chainOf.assign(nE, -1);
  auto walk = [&](Mesh::HalfedgeHandle start, bool fromCorner) {
    SharpChain c;
    const int id = static_cast<int>(r.chains.size());
    const auto startVertex = mesh.from_vertex_handle(start);
    auto h = start;
    for (std::size_t guard = 0; guard <= nE; ++guard) {
      const int e = mesh.edge_handle(h).idx();
      r.chainOf[e] = id;
      c.halfedges.push_back(h);
      const auto w = mesh.to_vertex_handle(h);
      if (corner[w.idx()] || w == startVertex) break;
      Mesh::HalfedgeHandle next;  // the other sharp edge at w (it has two)
      for (auto o : mesh.voh_range(w))
        if (mesh.edge_handle(o).idx() != e && feature[mesh.edge_handle(o).idx()]) next = o;
      if (!next.is_valid() || r.chainOf[mesh.edge_handle(next).idx()] >= 0) break;
      h = next;
    }
    if (fromCorner) c.from = startVertex.idx(), c.to = mesh.to_vertex_handle(c.halfedges.back()).idx();
    r.chains.push_back(std::move(c));
  };
  for (auto v : mesh.vertices())
    if (corner[v.idx()])
      for (auto h : mesh.voh_range(v))
        if (feature[mesh.edge_handle(h).idx()] && r.chainOf[mesh.edge_handle(h).idx()] < 0) walk(h, true);
  for (auto e : mesh.edges())
    if (feature[e.idx()] && r.chainOf[e.idx()] < 0) walk(mesh.halfedge_handle(e, 0), false);
  return r;
}

// The crease rule of feature_curves.h: `feature` without the chains it drops. Split the feature
// edges into chains at corners (a feature degree ≠ 2 or a turn above cornerAngle); join chains
// through corners where two of them continue each other (turn ≤ cornerAngle, same dihedral sign;
// the straightest pairs first) into creases; drop every chain whose crease is shorter than
// minLength unless both its ends meet a long crease. The threshold is raised in kRounds steps to
// minLength, each repeated until nothing changes, so the shortest spurs go first and the crease
// pieces they separated are joined before they are judged.
EdgeData<bool> keepLongCreases(const Mesh& mesh, const Geometry& geometry, double minLength, double cornerAngle,
                               EdgeData<bool> feature) {
  constexpr int kRounds = 4;
  const std::size_t nE = mesh.n_edges(), nV = mesh.n_vertices();
  struct Chain {
    double length = 0;
    std::array<int, 2> endVertex{-1, -1}, endEdge{-1, -1};  // -1: a loop without corner
  };
  struct End {
    int vertex, chain, k;
  };
  auto edgeVector = [&](int e, int fromVertex) {  // edge e as a vector leaving fromVertex
    const auto h = mesh.halfedge_handle(mesh.edge_handle(e), 0);
    const Vec3 d = vertexPosition(mesh, mesh.to_vertex_handle(h)) - vertexPosition(mesh, mesh.from_vertex_handle(h));
    return mesh.from_vertex_handle(h).idx() == fromVertex ? d : Vec3(-d);
  };
  std::vector<int> chainOf;
  std::vector<Chain> chains;
  std::vector<End> ends;
  std::vector<int> parent;
  std::vector<double> creaseLength;
  auto root = [&](int c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  };
  // One pass at threshold tau; returns the number of chains dropped.
  auto pass = [&](double tau) {
    SharpChains sharp = featureChains(mesh, feature, cornerAngle);
    chainOf = std::move(sharp.chainOf);
    chains.clear();
    for (const SharpChain& sc : sharp.chains) {
      Chain c;
      for (auto h : sc.halfedges) c.length += geometry.length[mesh.edge_handle(h).idx()];
      if (sc.from >= 0) {
        c.endVertex = {sc.from, sc.to};
        c.endEdge = {mesh.edge_handle(sc.halfedges.front()).idx(), mesh.edge_handle(sc.halfedges.back()).idx()};
      }
      chains.push_back(c);
    }

    // Creases: pair the chain ends meeting at each corner, straightest continuation first.
    const int nC = static_cast<int>(chains.size());
    parent.resize(nC);
    std::iota(parent.begin(), parent.end(), 0);
    ends.clear();
    for (int c = 0; c < nC; ++c)
      for (int k = 0; k < 2; ++k)
        if (chains[c].endVertex[k] >= 0) ends.push_back({chains[c].endVertex[k], c, k});
    std::sort(ends.begin(), ends.end(), [](const End& a, const End& b) { return std::tie(a.vertex, a.chain, a.k) < std::tie(b.vertex, b.chain, b.k); });
    std::vector<std::tuple<double, int, int>> pairs;
    std::vector<bool> paired;
    for (std::size_t i = 0; i < ends.size();) {
      std::size_t j = i;
      while (j < ends.size() && ends[j].vertex == ends[i].vertex) ++j;
      if (j - i >= 2) {
        const int v = ends[i].vertex;
        pairs.clear();
        for (std::size_t a = i; a < j; ++a)
          for (std::size_t b = a + 1; b < j; ++b) {
            const int ea = chains[ends[a].chain].endEdge[ends[a].k], eb = chains[ends[b].chain].endEdge[ends[b].k];
            if ((geometry.dihedral[ea] > 0) != (geometry.dihedral[eb] > 0)) continue;
            const double turn = pathTurn(edgeVector(ea, v), edgeVector(eb, v));
            if (turn <= cornerAngle) pairs.emplace_back(turn, static_cast<int>(a - i), static_cast<int>(b - i));
          }
        std::sort(pairs.begin(), pairs.end());
        paired.assign(j - i, false);
        for (const auto& [turn, a, b] : pairs) {
          if (paired[a] || paired[b]) continue;
          paired[a] = paired[b] = true;
          const int ra = root(ends[i + a].chain), rb = root(ends[i + b].chain);
          if (ra != rb) parent[ra] = rb;
        }
      }
      i = j;
    }
    creaseLength.assign(nC, 0);
    for (int c = 0; c < nC; ++c) creaseLength[root(c)] += chains[c].length;
    auto isLong = [&](int c) { return creaseLength[root(c)] >= tau; };
    // A short chain is kept when both its ends meet a long crease (another chain's): it links two
    // creases (fandisk's short edges between two corners, 3–4 % of the diagonal).
    std::vector<int> longEnds(nV, 0);  // per corner: ends of long chains there
    for (const End& x : ends)
      if (isLong(x.chain)) ++longEnds[x.vertex];
    auto linksLongCreases = [&](int c) {  // for a short chain c (its own ends are not counted)
      const Chain& ch = chains[c];
      return ch.endVertex[0] >= 0 && longEnds[ch.endVertex[0]] > 0 && longEnds[ch.endVertex[1]] > 0;
    };
    std::vector<bool> drop(nC);
    int dropped = 0;
    for (int c = 0; c < nC; ++c)
      if (!isLong(c) && !linksLongCreases(c)) {
        drop[c] = true;
        ++dropped;
      }
    if (dropped)
      for (std::size_t e = 0; e < nE; ++e)
        if (feature[e] && drop[chainOf[e]]) feature[e] = false;
    return dropped;
  };
  for (int round = 1; round <= kRounds; ++round) {
    const double tau = minLength * round / kRounds;
    for (std::size_t guard = 0; guard <= nE; ++guard)
      if (pass(tau) == 0) break;
  }
  return feature;
}

// The twin rule of feature_curves.h: `feature` without the chains that lie along another chain
// sharing a corner with them, every vertex within kTwinWidth of their length of it (a slit filled
// with sliver triangles, whose every edge is sharp: camelhead's mouth). Chains are split at
// corners as in keepLongCreases; chains that are loops or return to their start take no part.
constexpr double kTwinWidth = 0.05;

EdgeData<bool> dropTwinChains(const Mesh& mesh, const Geometry& geometry, double cornerAngle, EdgeData<bool> feature) {
  struct Chain {
    std::vector<int> edges;
    std::vector<Vec3> points;
    int from = -1, to = -1;
    double length = 0;
  };
  std::vector<Chain> chains;
  for (const SharpChain& sc : featureChains(mesh, feature, cornerAngle).chains) {
    if (sc.from < 0 || sc.to == sc.from) continue;
    Chain c;
    c.from = sc.from, c.to = sc.to;
    c.points.push_back(vertexPosition(mesh, mesh.from_vertex_handle(sc.halfedges.front())));
    for (auto h : sc.halfedges) {
      c.edges.push_back(mesh.edge_handle(h).idx());
      c.length += geometry.length[c.edges.back()];
      c.points.push_back(vertexPosition(mesh, mesh.to_vertex_handle(h)));
    }
    chains.push_back(std::move(c));
  }
  auto distanceToPolyline = [](const Vec3& p, const std::vector<Vec3>& line) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const Vec3 d = line[i + 1] - line[i];
      const double t = d.squaredNorm() > 0 ? std::clamp((p - line[i]).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      best = std::min(best, (line[i] + t * d - p).norm());
    }
    return best;
  };
  auto oneSided = [&](const Chain& a, const Chain& b) {
    double w = 0;
    for (const Vec3& p : a.points) w = std::max(w, distanceToPolyline(p, b.points));
    return w;
  };
  // Longest first: a chain that lies along another sharing a corner with it goes; of two that lie
  // along each other (the same two corners) the longer goes and the shorter stays.
  std::vector<int> order(chains.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::tie(chains[b].length, b) < std::tie(chains[a].length, a);
  });
  std::vector<bool> dropped(chains.size(), false);
  auto shareCorner = [](const Chain& a, const Chain& b) {
    return a.from == b.from || a.from == b.to || a.to == b.from || a.to == b.to;
  };
  for (int b : order)
    for (int a = 0; a < static_cast<int>(chains.size()); ++a) {
      if (a == b || dropped[a] || !shareCorner(chains[a], chains[b])) continue;
      if (oneSided(chains[b], chains[a]) <= kTwinWidth * chains[b].length) {
        dropped[b] = true;
        for (int e : chains[b].edges) feature[e] = false;
        break;
      }
    }
  return feature;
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

    // Short creases: see keepLongCreases.
    if (options.feature_min_length_rel > 0)
      r.feature = keepLongCreases(mesh, geometry, options.feature_min_length_rel * geometry.bboxDiagonal, cornerAngle,
                                  std::move(r.feature));
    // Twin chains of a sliver slit: see dropTwinChains.
    if (options.feature_min_length_rel > 0)
      r.feature = dropTwinChains(mesh, geometry, cornerAngle, std::move(r.feature));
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
