#include "core/quads/quad_quality.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace mf {

namespace {

// Distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5: closest point by
// Voronoi regions).
double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  Vec3 bp = p - b;
  double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  Vec3 cp = p - c;
  double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  double denom = 1 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Uniform grid of triangles for nearest-distance queries.
class TriangleGrid {
 public:
  TriangleGrid(std::vector<std::array<Vec3, 3>> tris) : tris_(std::move(tris)) {
    lo_ = Vec3::Constant(1e300);
    Vec3 hi = Vec3::Constant(-1e300);
    for (auto& t : tris_)
      for (auto& v : t) lo_ = lo_.cwiseMin(v), hi = hi.cwiseMax(v);
    double diag = (hi - lo_).norm();
    cell_ = std::max(diag / std::cbrt(std::max<double>(1, tris_.size())) , 1e-12 * std::max(diag, 1.0));
    for (std::size_t i = 0; i < tris_.size(); ++i) {
      Vec3 a = tris_[i][0].cwiseMin(tris_[i][1]).cwiseMin(tris_[i][2]);
      Vec3 b = tris_[i][0].cwiseMax(tris_[i][1]).cwiseMax(tris_[i][2]);
      auto ka = key(a), kb = key(b);
      for (long x = ka[0]; x <= kb[0]; ++x)
        for (long y = ka[1]; y <= kb[1]; ++y)
          for (long z = ka[2]; z <= kb[2]; ++z) cells_[hash(x, y, z)].push_back(static_cast<int>(i));
    }
  }
  double distance(const Vec3& p) const {
    if (tris_.empty()) return 0;
    auto k = key(p);
    double best = 1e300;
    for (long ring = 0; ring < 1000; ++ring) {
      for (long x = k[0] - ring; x <= k[0] + ring; ++x)
        for (long y = k[1] - ring; y <= k[1] + ring; ++y)
          for (long z = k[2] - ring; z <= k[2] + ring; ++z) {
            if (std::max({std::abs(x - k[0]), std::abs(y - k[1]), std::abs(z - k[2])}) != ring) continue;
            auto it = cells_.find(hash(x, y, z));
            if (it == cells_.end()) continue;
            for (int i : it->second) best = std::min(best, pointTriangleDistance(p, tris_[i][0], tris_[i][1], tris_[i][2]));
          }
      if (best <= ring * cell_) break;  // every cell beyond this ring is farther than `best`
    }
    return best;
  }

 private:
  std::array<long, 3> key(const Vec3& p) const {
    return {long(std::floor((p.x() - lo_.x()) / cell_)), long(std::floor((p.y() - lo_.y()) / cell_)),
            long(std::floor((p.z() - lo_.z()) / cell_))};
  }
  static long long hash(long x, long y, long z) { return (x * 73856093LL) ^ (y * 19349663LL) ^ (z * 83492791LL); }
  std::vector<std::array<Vec3, 3>> tris_;
  Vec3 lo_;
  double cell_;
  std::unordered_map<long long, std::vector<int>> cells_;
};

double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

}  // namespace

QuadQuality measureQuadQuality(const Mesh& mesh, const Geometry& geometry, const CutGraph& cut, const QuadMesh& q,
                               double gridSpacing, bool extractionClean) {
  QuadQuality r;
  r.count = q.quads.size();
  // Edge use: directed edges must be unique, undirected ones used at most twice.
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : q.quads)
    for (int k = 0; k < 4; ++k) ++directed[{f[k], f[(k + 1) % 4]}];
  bool manifold = true;
  std::size_t boundary = 0;
  std::vector<int> valence(q.positions.size(), 0);
  std::vector<char> onBoundary(q.positions.size(), 0);
  for (const auto& [e, n] : directed) {
    if (n > 1) manifold = false;
    bool twin = directed.count({e.second, e.first}) > 0;
    if (!twin) ++boundary, onBoundary[e.first] = onBoundary[e.second] = 1;
    if (e.first < e.second || !twin) ++valence[e.first], ++valence[e.second];
  }
  bool degenerate = false;
  for (const auto& f : q.quads)
    for (int k = 0; k < 4; ++k)
      for (int l = k + 1; l < 4; ++l) degenerate |= f[k] == f[l];
  r.manifold = manifold && !degenerate && !q.quads.empty();
  r.boundaryEdges = boundary;
  r.closed = boundary == 0 && !q.quads.empty();
  r.pureQuad = extractionClean && !q.quads.empty() && !degenerate;
  std::vector<char> used(q.positions.size(), 0);
  for (const auto& f : q.quads)
    for (int v : f) used[v] = 1;
  for (std::size_t v = 0; v < q.positions.size(); ++v) {
    if (!used[v]) continue;
    bool ok = onBoundary[v] ? (valence[v] == 2 || valence[v] == 3) : valence[v] == 4;
    if (!ok) ++r.irregularVertices;
  }

  // Corner angles against the frame's own angle; scaled Jacobians against the input normal.
  double devSum = 0, minJ = 1e300, sizeDev = 0;
  std::size_t corners = 0, edges = 0;
  for (const auto& f : q.quads) {
    int src = q.sourceFace[f[0]];
    // The quad's own normal (from its diagonals), flipped when it disagrees with the surface under it:
    // a quad folded against the input gets negative Jacobians.
    Vec3 surface = Vec3::Zero();
    for (int v : f) surface += geometry.normal[q.sourceFace[v]];
    Vec3 n = (q.positions[f[2]] - q.positions[f[0]]).cross(q.positions[f[3]] - q.positions[f[1]]);
    n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3(geometry.normal[src]);
    if (n.dot(surface) < 0) n = -n;
    const Mat2& F = cut.frame[src];
    Vec3 v0 = F(0, 0) * geometry.e1[src] + F(1, 0) * geometry.e2[src];
    Vec3 v1 = F(0, 1) * geometry.e1[src] + F(1, 1) * geometry.e2[src];
    double frameAngle = angleBetween(v0, v1);
    for (int k = 0; k < 4; ++k) {
      Vec3 p = q.positions[f[k]], a = q.positions[f[(k + 1) % 4]] - p, b = q.positions[f[(k + 3) % 4]] - p;
      double an = a.norm(), bn = b.norm();
      if (an <= 0 || bn <= 0) { minJ = std::min(minJ, 0.0); continue; }
      double angle = angleBetween(a, b);
      devSum += std::min(std::abs(angle - frameAngle), std::abs(angle - (kPi - frameAngle)));
      ++corners;
      minJ = std::min(minJ, a.cross(b).dot(n) / (an * bn));
      // Size: the edge against h times the frame vector it follows.
      double l0 = gridSpacing * v0.norm(), l1 = gridSpacing * v1.norm();
      double c0 = std::abs(a.normalized().dot(v0.normalized())), c1 = std::abs(a.normalized().dot(v1.normalized()));
      double expected = c0 >= c1 ? l0 : l1;
      sizeDev += std::abs(an / expected - 1);
      ++edges;
    }
  }
  r.angleDeviationMeanDeg = corners ? devSum / corners * 180 / kPi : 0;
  r.minScaledJacobian = corners ? minJ : 0;
  r.sizeDeviationPct = edges ? 100 * sizeDev / edges : 0;

  // Symmetric Hausdorff distance, sampled at vertices and face centres of both meshes.
  std::vector<std::array<Vec3, 3>> input, output;
  auto P = [&](Mesh::VertexHandle v) { auto p = mesh.point(v); return Vec3(p[0], p[1], p[2]); };
  for (auto fh : mesh.faces()) {
    std::array<Vec3, 3> t;
    int i = 0;
    for (auto v : mesh.fv_range(fh)) t[i++] = P(v);
    input.push_back(t);
  }
  for (const auto& f : q.quads) {
    output.push_back({q.positions[f[0]], q.positions[f[1]], q.positions[f[2]]});
    output.push_back({q.positions[f[0]], q.positions[f[2]], q.positions[f[3]]});
  }
  double h = 0;
  if (!output.empty()) {
    TriangleGrid in(input), out(output);
    for (auto v : mesh.vertices()) h = std::max(h, out.distance(P(v)));
    for (const auto& f : q.quads)
      h = std::max(h, in.distance(0.25 * (q.positions[f[0]] + q.positions[f[1]] + q.positions[f[2]] + q.positions[f[3]])));
  }
  r.hausdorffRel = geometry.bboxDiagonal > 0 ? h / geometry.bboxDiagonal : 0;
  return r;
}

}  // namespace mf
