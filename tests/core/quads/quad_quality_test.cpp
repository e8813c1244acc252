// measureQuadQuality's Hausdorff distance against its definition: the symmetric distance sampled at
// the input's vertices (to the quads, each split along a diagonal) and at the quads' centres (to the
// input), computed here by brute force over every triangle.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/quads/quad_quality.h"
#include "mesh_builders.h"

namespace mf {
namespace {

// Distance from p to triangle abc: to its plane when the projection falls inside, else to the
// nearest of its three sides (a different construction from the library's Voronoi-region one).
double distanceToTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  auto toSegment = [&](const Vec3& u, const Vec3& v) {
    const Vec3 d = v - u;
    const double s = std::clamp((p - u).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (p - (u + s * d)).norm();
  };
  const Vec3 n = (b - a).cross(c - a);
  const Vec3 q = p - ((p - a).dot(n) / n.squaredNorm()) * n;  // projection onto the plane
  const bool inside = (b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 &&
                      (a - c).cross(q - c).dot(n) >= 0;
  if (inside) return (p - q).norm();
  return std::min({toSegment(a, b), toSegment(b, c), toSegment(c, a)});
}

TEST(QuadQuality, HausdorffIsTheBruteForceOne) {
  // Input: an icosphere (R = 1, 1,280 faces). Output: a latitude–longitude band of quads on a
  // sphere of radius 1.03 between ±60° (so the input's polar caps are far from every quad and set
  // the input → quads distance), plus one stray quad at distance ~4 (a broken extraction), whose
  // centre sets the quads → input distance and lies beyond the search's rings (the fallback over all
  // triangles). The grid search may stop a sample early only where that cannot change the maximum,
  // so the result is the brute-force maximum, to rounding.
  Mesh mesh = test::icosphere(1, 3);
  GeometryOptions go;
  go.curvature_tensor = false;
  GeometryResult g = computeGeometry(mesh, go);
  ASSERT_TRUE(g.status.ok()) << g.status.message;
  QuadMesh q;
  const int nLat = 6, nLon = 16;
  const double R = 1.03, kDeg = kPi / 180;
  for (int i = 0; i <= nLat; ++i)
    for (int j = 0; j < nLon; ++j) {
      const double lat = (-60 + 120.0 * i / nLat) * kDeg, lon = 2 * kPi * j / nLon;
      q.positions.emplace_back(R * std::cos(lat) * std::cos(lon), R * std::cos(lat) * std::sin(lon), R * std::sin(lat));
    }
  for (int i = 0; i < nLat; ++i)
    for (int j = 0; j < nLon; ++j) {
      const int a = i * nLon + j, b = i * nLon + (j + 1) % nLon;
      q.quads.push_back({a, b, b + nLon, a + nLon});
    }
  const int s = static_cast<int>(q.positions.size());
  for (const Vec3& p : {Vec3(5, 0, 0), Vec3(5, 0.2, 0), Vec3(5, 0.2, 0.2), Vec3(5, 0, 0.2)}) q.positions.push_back(p);
  q.quads.push_back({s, s + 1, s + 2, s + 3});
  q.sourceFace.assign(q.positions.size(), 0);
  CutGraph cut;
  cut.frame.assign(mesh.n_faces(), Mat2::Identity());

  // Brute force.
  std::vector<std::array<Vec3, 3>> input, output;
  for (auto f : mesh.faces()) {
    std::array<Vec3, 3> t;
    int k = 0;
    for (auto v : mesh.fv_range(f)) t[k++] = vertexPosition(mesh, v);
    input.push_back(t);
  }
  for (const auto& f : q.quads) {
    output.push_back({q.positions[f[0]], q.positions[f[1]], q.positions[f[2]]});
    output.push_back({q.positions[f[0]], q.positions[f[2]], q.positions[f[3]]});
  }
  auto nearest = [](const Vec3& p, const std::vector<std::array<Vec3, 3>>& tris) {
    double best = 1e300;
    for (const auto& t : tris) best = std::min(best, distanceToTriangle(p, t[0], t[1], t[2]));
    return best;
  };
  double toQuads = 0, toInput = 0;
  for (auto v : mesh.vertices()) toQuads = std::max(toQuads, nearest(vertexPosition(mesh, v), output));
  for (const auto& f : q.quads)
    toInput = std::max(toInput, nearest(0.25 * (q.positions[f[0]] + q.positions[f[1]] + q.positions[f[2]] + q.positions[f[3]]), input));
  const double expected = std::max(toQuads, toInput) / g.geometry.bboxDiagonal;

  const QuadQuality quality = measureQuadQuality(mesh, g.geometry, cut, q, 0.3, true);
  std::printf("[hausdorff] input → quads %.6f, quads → input %.6f, relative %.6f (measured %.6f)\n", toQuads, toInput,
              expected, quality.hausdorffRel);
  EXPECT_GT(toQuads, 0.3);   // the polar caps, ~1 − cos 30° below the band's rim at least
  EXPECT_GT(toInput, 3.5);   // the stray quad
  EXPECT_NEAR(quality.hausdorffRel, expected, 1e-12 * expected);

  // Without the stray quad the maximum is the polar caps' distance, found by the ring search alone.
  q.quads.pop_back();
  q.positions.resize(s);
  q.sourceFace.resize(s);
  output.resize(output.size() - 2);
  double toInputBand = 0;
  for (const auto& f : q.quads)
    toInputBand = std::max(toInputBand, nearest(0.25 * (q.positions[f[0]] + q.positions[f[1]] + q.positions[f[2]] + q.positions[f[3]]), input));
  const double expectedBand = std::max(toQuads, toInputBand) / g.geometry.bboxDiagonal;
  EXPECT_NEAR(measureQuadQuality(mesh, g.geometry, cut, q, 0.3, true).hausdorffRel, expectedBand, 1e-12 * expectedBand);
}

}  // namespace
}  // namespace mf
