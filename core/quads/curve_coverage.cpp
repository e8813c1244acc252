#include "core/quads/curve_coverage.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>
#include <utility>

namespace mf {

CurveCoverage measureCurveCoverage(const Mesh& mesh, const Geometry& geometry, const QuadMesh& quads,
                                   const std::vector<char>& curveEdgeState) {
  CurveCoverage c;
  c.curves = geometry.curves.size();
  if (geometry.curves.empty()) return c;
  const int nE = static_cast<int>(mesh.n_edges());
  // Each curve edge: its curve, its place along it, and whether the curve runs along halfedge(e, 0).
  struct Place {
    int curve = -1, index = 0;
    bool forward = true;
  };
  std::vector<Place> place(nE);
  for (int k = 0; k < static_cast<int>(geometry.curves.size()); ++k) {
    const auto& hs = geometry.curves[k].halfedges;
    for (int i = 0; i < static_cast<int>(hs.size()); ++i) {
      Mesh::HalfedgeHandle h(hs[i]);
      const int e = mesh.edge_handle(h).idx();
      place[e] = {k, i, h == mesh.halfedge_handle(Mesh::EdgeHandle(e), 0)};
    }
  }
  std::unordered_set<std::uint64_t> quadEdges;
  std::vector<char> used(quads.positions.size(), 0), inPatch(quads.positions.size(), 0);
  const bool patches = quads.patch.size() == quads.quads.size();
  for (std::size_t i = 0; i < quads.quads.size(); ++i)
    for (int k = 0; k < 4; ++k) {
      const auto& q = quads.quads[i];
      quadEdges.insert(quadEdgeKey(q[k], q[(k + 1) % 4]));
      used[q[k]] = 1;
      if (patches && quads.patch[i] >= 0) inPatch[q[k]] = 1;
    }
  const double tol = 1e-7 * geometry.bboxDiagonal;
  // Per curve: (arc parameter = edge index + fraction along it, quad vertex).
  std::vector<std::vector<std::pair<double, int>>> onCurve(geometry.curves.size());
  std::vector<int> candidates;
  c.quadVertexOnCurve.assign(quads.positions.size(), 0);
  for (int v = 0; v < static_cast<int>(quads.positions.size()); ++v) {
    const int f = v < static_cast<int>(quads.sourceFace.size()) ? quads.sourceFace[v] : -1;
    if (!used[v] || f < 0 || f >= static_cast<int>(mesh.n_faces())) continue;
    candidates.clear();
    for (auto fv : mesh.fv_range(Mesh::FaceHandle(f)))
      for (auto h : mesh.voh_range(fv)) {
        const int e = mesh.edge_handle(h).idx();
        if (place[e].curve >= 0) candidates.push_back(e);
      }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    const Vec3& p = quads.positions[v];
    for (int e : candidates) {
      auto h = mesh.halfedge_handle(Mesh::EdgeHandle(e), 0);
      const Vec3 a = vertexPosition(mesh, mesh.from_vertex_handle(h)), b = vertexPosition(mesh, mesh.to_vertex_handle(h));
      const double len2 = (b - a).squaredNorm();
      double t = len2 > 0 ? std::clamp((p - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
      if (!((a + t * (b - a) - p).norm() < tol)) continue;
      // At a curve vertex (within the same tolerance): exactly there, so that its arc parameter is
      // the same integer from both edges and on every platform (round-off would put it a hair
      // inside one edge, and count that edge into a gap or not by the last bit).
      if ((p - a).norm() < tol) t = 0;
      else if ((p - b).norm() < tol) t = 1;
      const Place& pl = place[e];
      onCurve[pl.curve].push_back({pl.index + (pl.forward ? t : 1 - t), v});
      c.quadVertexOnCurve[v] = 1;
    }
  }
  // The ends of open curves that must be quad vertices: where another curve ends too (a corner or a
  // junction of features, which is an integer point of the grid) or on the boundary. A feature
  // that fades out in a smooth region (a dangling end, only this curve's) ends wherever its
  // iso-line meets the grid.
  auto curveEnd = [&](const FeatureCurve& curve, bool last) {
    Mesh::HalfedgeHandle h(last ? curve.halfedges.back() : curve.halfedges.front());
    return (last ? mesh.to_vertex_handle(h) : mesh.from_vertex_handle(h)).idx();
  };
  std::vector<int> ends(mesh.n_vertices(), 0);
  for (const FeatureCurve& curve : geometry.curves)
    if (!curve.closed && !curve.halfedges.empty()) ++ends[curveEnd(curve, false)], ++ends[curveEnd(curve, true)];
  std::vector<char> anchored(mesh.n_vertices(), 0);
  for (auto vh : mesh.vertices()) anchored[vh.idx()] = ends[vh.idx()] >= 2 || mesh.is_boundary(vh);
  // A quad edge joining two vertices on a curve cuts across it when the curve's vertices between
  // them stray from the segment by more than kMaxChordSagitta of its length: a circular arc does
  // so when it turns by more than ~110° (a chord of a smooth curve's grid cells strays by
  // cell/(8·radius), ~0.1 where a cell is a radius long); a repair patch's chord over a
  // finger tip of the boundary strays by half its length.
  constexpr double kMaxChordSagitta = 0.25;
  auto cutsAcross = [&](const FeatureCurve& curve, double sa, double sb, const Vec3& a, const Vec3& b) {
    const int n = static_cast<int>(curve.halfedges.size());
    const Vec3 d = b - a;
    const double len2 = d.squaredNorm();
    if (!(len2 > 0)) return false;
    for (int i = static_cast<int>(std::floor(sa)) + 1; i < sb; ++i) {  // curve vertices strictly between
      const Vec3 p = vertexPosition(mesh, mesh.from_vertex_handle(Mesh::HalfedgeHandle(curve.halfedges[i % n])));
      const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
      if ((a + t * d - p).norm() > kMaxChordSagitta * std::sqrt(len2)) return true;
    }
    return false;
  };
  std::vector<char> faceListed(mesh.n_faces(), 0), inGap(nE, 0);
  // Curve edges from..to-1 (indices mod size) in a gap between quad vertices a and b (−1: none);
  // endVertex: the mesh vertex of a curve end the gap runs to (−1: none). One cause for the whole
  // gap: the parameterization's, when it freed or dropped an edge of it (or a curve edge at that end:
  // a junction whose other curve was freed is no grid point either), else a repair patch beside it.
  const auto stateOf = [&](int e) { return e < static_cast<int>(curveEdgeState.size()) ? curveEdgeState[e] : kCurveEdgeIsoLine; };
  auto noteEdges = [&](const FeatureCurve& curve, int from, int to, int a, int b, int endVertex) {
    const int n = static_cast<int>(curve.halfedges.size());
    auto edgeAt = [&](int i) { return Mesh::HalfedgeHandle(curve.halfedges[((i % n) + n) % n]); };
    bool freed = false, dropped = false;
    for (int i = from; i < to; ++i) {
      const char st = stateOf(mesh.edge_handle(edgeAt(i)).idx());
      freed = freed || st == kCurveEdgeFreed;
      dropped = dropped || st == kCurveEdgeDropped;
    }
    if (endVertex >= 0)
      for (auto h : mesh.voh_range(Mesh::VertexHandle(endVertex))) {
        const char st = stateOf(mesh.edge_handle(h).idx());
        freed = freed || st == kCurveEdgeFreed;
        dropped = dropped || st == kCurveEdgeDropped;
      }
    const bool repaired = (a >= 0 && inPatch[a]) || (b >= 0 && inPatch[b]);
    std::size_t& counter = freed ? c.gapEdgesFreed : dropped ? c.gapEdgesDropped : repaired ? c.gapEdgesInRepairs : c.gapEdgesOther;
    std::vector<Vec3>& line = c.polylines.emplace_back();
    line.push_back(vertexPosition(mesh, mesh.from_vertex_handle(edgeAt(from))));
    for (int i = from; i < to; ++i) line.push_back(vertexPosition(mesh, mesh.to_vertex_handle(edgeAt(i))));
    for (int i = from; i < to; ++i) {
      const Mesh::HalfedgeHandle h = edgeAt(i);
      const int e = mesh.edge_handle(h).idx();
      if (inGap[e]) continue;
      inGap[e] = 1;
      ++c.gapEdges;
      ++counter;
      c.gapLength += geometry.length[e];
      for (auto side : {h, mesh.opposite_halfedge_handle(h)}) {
        auto fh = mesh.face_handle(side);
        if (!fh.is_valid() || faceListed[fh.idx()]) continue;
        faceListed[fh.idx()] = 1;
        c.faces.push_back(fh.idx());
      }
    }
  };
  for (std::size_t k = 0; k < geometry.curves.size(); ++k) {
    const FeatureCurve& curve = geometry.curves[k];
    const int n = static_cast<int>(curve.halfedges.size());
    if (n == 0) continue;
    for (int hi : curve.halfedges) c.length += geometry.length[mesh.edge_handle(Mesh::HalfedgeHandle(hi)).idx()];
    auto& pts = onCurve[k];
    std::sort(pts.begin(), pts.end());
    std::vector<std::pair<double, int>> seq;
    for (const auto& pv : pts)
      if (seq.empty() || seq.back().second != pv.second) seq.push_back(pv);
    if (curve.closed && seq.size() > 1 && seq.front().second == seq.back().second) seq.pop_back();
    std::size_t gapsHere = 0;
    const bool anchoredFirst = !curve.closed && anchored[curveEnd(curve, false)];
    const bool anchoredLast = !curve.closed && anchored[curveEnd(curve, true)];
    auto stretch = [&](double fromArc, int quadFrom, bool anchoredFrom, double toArc, int quadTo, bool anchoredTo) {
      c.stretches.push_back({static_cast<int>(k), fromArc, toArc, quadFrom, quadTo, anchoredFrom, anchoredTo});
    };
    if (seq.size() < (curve.closed ? 3u : 2u)) {
      gapsHere = 1;
      noteEdges(curve, 0, n, seq.empty() ? -1 : seq.front().second, seq.empty() ? -1 : seq.back().second, -1);
      if (!curve.closed && seq.empty()) stretch(0, -1, anchoredFirst, n, -1, anchoredLast);
      if (!curve.closed && seq.size() == 1) {
        stretch(0, -1, anchoredFirst, seq[0].first, seq[0].second, false);
        stretch(seq[0].first, seq[0].second, false, n, -1, anchoredLast);
      }
    } else {
      if (!curve.closed) {  // an anchored end must be a quad vertex
        const Vec3 first = vertexPosition(mesh, mesh.from_vertex_handle(Mesh::HalfedgeHandle(curve.halfedges.front())));
        const Vec3 last = vertexPosition(mesh, mesh.to_vertex_handle(Mesh::HalfedgeHandle(curve.halfedges.back())));
        if (anchored[curveEnd(curve, false)] && (quads.positions[seq.front().second] - first).norm() >= tol) {
          ++gapsHere;
          noteEdges(curve, 0, std::max(1, static_cast<int>(std::ceil(seq.front().first))), seq.front().second, -1,
                    curveEnd(curve, false));
          stretch(0, -1, true, seq.front().first, seq.front().second, false);
        }
        if (anchored[curveEnd(curve, true)] && (quads.positions[seq.back().second] - last).norm() >= tol) {
          ++gapsHere;
          noteEdges(curve, static_cast<int>(std::floor(seq.back().first)), n, seq.back().second, -1, curveEnd(curve, true));
          stretch(seq.back().first, seq.back().second, false, n, -1, true);
        }
      }
      const std::size_t pairs = curve.closed ? seq.size() : seq.size() - 1;
      for (std::size_t i = 0; i < pairs; ++i) {
        const auto& [sa, a] = seq[i];
        const auto& [sb0, b] = seq[(i + 1) % seq.size()];
        const double sb = i + 1 < seq.size() ? sb0 : sb0 + n;  // the closing pair wraps past the curve's start
        if (quadEdges.count(quadEdgeKey(a, b)) && !cutsAcross(curve, sa, sb, quads.positions[a], quads.positions[b])) continue;
        ++gapsHere;
        noteEdges(curve, static_cast<int>(std::floor(sa)), std::max(static_cast<int>(std::ceil(sb)), static_cast<int>(std::floor(sa)) + 1), a, b,
                  -1);
        stretch(sa, a, false, sb, b, false);
      }
    }
    c.gaps += gapsHere;
    c.curvesWithGaps += gapsHere > 0;
  }
  return c;
}

}  // namespace mf
