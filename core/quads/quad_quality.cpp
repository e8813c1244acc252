#include "core/quads/quad_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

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

// Uniform grid of triangles for nearest-distance queries: the cells a triangle's bounding box
// overlaps each list it, in one array ordered by cell (CSR) with an open-addressing table from
// cell to its range. The cell is the triangles' mean bounding-box extent, so a cell holds a few
// triangles and a query near the surface finds its nearest ones in the first ring of cells.
// Before: one cell per diag/∛#triangles (~60 triangles of a 268,686-face scan in a cell, and at
// least the 27 cells around a query searched), in an unordered_map of vectors.
class TriangleGrid {
 public:
  explicit TriangleGrid(std::vector<std::array<Vec3, 3>> tris) : tris_(std::move(tris)) {
    lo_ = Vec3::Constant(1e300);
    Vec3 hi = Vec3::Constant(-1e300);
    double extentSum = 0;
    for (auto& t : tris_) {
      const Vec3 a = t[0].cwiseMin(t[1]).cwiseMin(t[2]), b = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
      lo_ = lo_.cwiseMin(a);
      hi = hi.cwiseMax(b);
      extentSum += (b - a).maxCoeff();
    }
    if (tris_.empty()) return;
    const double diag = (hi - lo_).norm();
    // At least diag / 2¹⁸ per cell, so cell coordinates stay small and the grid at most ~2⁵⁴ cells.
    cell_ = std::max({extentSum / static_cast<double>(tris_.size()), diag * 0x1p-18, 1e-12 * std::max(diag, 1.0)});
    maxRing_ = static_cast<long>(std::ceil(diag / cell_)) + 1;
    // (cell, triangle) pairs sorted by cell → CSR.
    std::vector<std::pair<std::uint64_t, int>> pairs;
    pairs.reserve(tris_.size() * 4);
    for (std::size_t i = 0; i < tris_.size(); ++i) {
      const auto& t = tris_[i];
      auto ka = key(t[0].cwiseMin(t[1]).cwiseMin(t[2])), kb = key(t[0].cwiseMax(t[1]).cwiseMax(t[2]));
      for (long x = ka[0]; x <= kb[0]; ++x)
        for (long y = ka[1]; y <= kb[1]; ++y)
          for (long z = ka[2]; z <= kb[2]; ++z) pairs.emplace_back(pack(x, y, z), static_cast<int>(i));
    }
    std::sort(pairs.begin(), pairs.end());
    std::size_t cells = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) cells += k == 0 || pairs[k].first != pairs[k - 1].first;
    std::size_t capacity = 16;
    while (capacity < 2 * cells) capacity *= 2;
    slotKey_.assign(capacity, kEmpty);
    slotStart_.assign(capacity, 0);
    slotEnd_.assign(capacity, 0);
    triangles_.resize(pairs.size());
    for (std::size_t k = 0; k < pairs.size();) {
      std::size_t end = k;
      while (end < pairs.size() && pairs[end].first == pairs[k].first) {
        triangles_[end] = pairs[end].second;
        ++end;
      }
      std::size_t slot = mix(pairs[k].first) & (capacity - 1);
      while (slotKey_[slot] != kEmpty) slot = (slot + 1) & (capacity - 1);
      slotKey_[slot] = pairs[k].first;
      slotStart_[slot] = static_cast<int>(k);
      slotEnd_[slot] = static_cast<int>(end);
      k = end;
    }
  }

  // The distance from p to the nearest triangle; or, as soon as some triangle is within `enough`,
  // that triangle's distance (≤ enough: the caller only needs to know it is not above).
  double distance(const Vec3& p, double enough = -1) const {
    if (tris_.empty()) return 0;
    const auto k = key(p);
    double best = 1e300;
    auto visit = [&](long x, long y, long z) {
      const std::uint64_t c = pack(x, y, z);
      for (std::size_t slot = mix(c) & (slotKey_.size() - 1);; slot = (slot + 1) & (slotKey_.size() - 1)) {
        if (slotKey_[slot] == kEmpty) return false;
        if (slotKey_[slot] != c) continue;
        for (int j = slotStart_[slot]; j < slotEnd_[slot]; ++j) {
          const auto& t = tris_[triangles_[j]];
          best = std::min(best, pointTriangleDistance(p, t[0], t[1], t[2]));
        }
        return best <= enough;
      }
    };
    // The query's offset inside its own cell: after ring r, every unsearched point is at least
    // r·cell + (the offset to the nearest wall of its own cell) away.
    double wall = 1e300;
    for (int a = 0; a < 3; ++a) {
      const double u = (p[a] - lo_[a]) / cell_ - static_cast<double>(k[a]);
      wall = std::min({wall, u, 1 - u});
    }
    wall = std::max(0.0, wall) * cell_;
    // Rings beyond the grid's extent (from p's cell) hold nothing new: past maxRing_ of the
    // nearest grid cell every cell is empty.
    long outside = 0;
    for (int a = 0; a < 3; ++a) outside = std::max({outside, -k[a], k[a] - maxRing_});
    const long lastRing = outside + maxRing_;
    // Far from every triangle (more than kMaxRings cells: a stray sample of a broken mesh), the
    // rings would cost more than a pass over all triangles.
    if (lastRing > kMaxRings) {
      for (long ring = 0; ring <= kMaxRings; ++ring) {
        if (searchRing(k, ring, visit)) return best;
        if (best <= static_cast<double>(ring) * cell_ + wall) return best;
      }
      for (const auto& t : tris_) {
        best = std::min(best, pointTriangleDistance(p, t[0], t[1], t[2]));
        if (best <= enough) return best;
      }
      return best;
    }
    for (long ring = 0; ring <= lastRing; ++ring) {
      if (searchRing(k, ring, visit)) return best;
      if (best <= static_cast<double>(ring) * cell_ + wall) break;  // every cell beyond this ring is farther than `best`
    }
    return best;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  static constexpr long kMaxRings = 16;
  // The cells at Chebyshev distance `ring` from cell k; true as soon as `visit` says enough.
  template <class Visit>
  static bool searchRing(const std::array<long, 3>& k, long ring, Visit& visit) {
    for (long x = k[0] - ring; x <= k[0] + ring; ++x)
      for (long y = k[1] - ring; y <= k[1] + ring; ++y) {
        if (std::abs(x - k[0]) == ring || std::abs(y - k[1]) == ring) {
          for (long z = k[2] - ring; z <= k[2] + ring; ++z)
            if (visit(x, y, z)) return true;
        } else if (visit(x, y, k[2] - ring) || visit(x, y, k[2] + ring)) {
          return true;
        }
      }
    return false;
  }
  std::array<long, 3> key(const Vec3& p) const {
    return {long(std::floor((p.x() - lo_.x()) / cell_)), long(std::floor((p.y() - lo_.y()) / cell_)),
            long(std::floor((p.z() - lo_.z()) / cell_))};
  }
  // 21 bits per coordinate, offset so that the rings around a query outside the box stay distinct.
  static std::uint64_t pack(long x, long y, long z) {
    auto u = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1fffff; };
    return u(x) | u(y) << 21 | u(z) << 42;
  }
  static std::uint64_t mix(std::uint64_t c) {  // splitmix64's finaliser
    c ^= c >> 30;
    c *= 0xbf58476d1ce4e5b9ULL;
    c ^= c >> 27;
    c *= 0x94d049bb133111ebULL;
    return c ^ (c >> 31);
  }
  std::vector<std::array<Vec3, 3>> tris_;
  Vec3 lo_;
  double cell_ = 1;
  long maxRing_ = 0;
  std::vector<std::uint64_t> slotKey_;
  std::vector<int> slotStart_, slotEnd_, triangles_;
};

double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

}  // namespace

Vec3 quadNormal(const Geometry& geometry, const QuadMesh& q, int quad) {
  const auto& f = q.quads[quad];
  Vec3 surface = Vec3::Zero();
  for (int v : f) surface += geometry.normal[q.sourceFace[v]];
  Vec3 n = (q.positions[f[2]] - q.positions[f[0]]).cross(q.positions[f[3]] - q.positions[f[1]]);
  n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3(geometry.normal[q.sourceFace[f[0]]]);
  return n.dot(surface) < 0 ? Vec3(-n) : n;
}

double quadMinScaledJacobian(const Geometry& geometry, const QuadMesh& q, int quad) {
  const auto& f = q.quads[quad];
  const Vec3 n = quadNormal(geometry, q, quad);
  double j = 1;
  for (int k = 0; k < 4; ++k) {
    const Vec3 p = q.positions[f[k]], a = q.positions[f[(k + 1) % 4]] - p, b = q.positions[f[(k + 3) % 4]] - p;
    const double an = a.norm(), bn = b.norm();
    j = std::min(j, an > 0 && bn > 0 ? a.cross(b).dot(n) / (an * bn) : 0.0);
  }
  return j;
}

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
  for (int quad = 0; quad < static_cast<int>(q.quads.size()); ++quad) {
    const auto& f = q.quads[quad];
    int src = q.sourceFace[f[0]];
    const Vec3 n = quadNormal(geometry, q, quad);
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
    // A sample whose distance cannot raise the maximum so far stops at the first triangle within
    // it (TriangleGrid::distance's `enough`): the maximum is the same, to the last bit.
    TriangleGrid in(std::move(input)), out(std::move(output));
    for (auto v : mesh.vertices()) h = std::max(h, out.distance(P(v), h));
    for (const auto& f : q.quads)
      h = std::max(h, in.distance(0.25 * (q.positions[f[0]] + q.positions[f[1]] + q.positions[f[2]] + q.positions[f[3]]), h));
  }
  r.hausdorffRel = geometry.bboxDiagonal > 0 ? h / geometry.bboxDiagonal : 0;
  return r;
}

}  // namespace mf
