// Feature detection on noisy input (GeometryOptions::feature_min_length_rel, feature_curves.h):
// a scanned-looking cube keeps its 12 creases and loses the noise fragments; the option's
// default is the design's; out-of-range values are refused.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <tuple>
#include <vector>

#include "core/design/design.h"
#include "core/geometry/geometry.h"
#include "geometry_checks.h"
#include "mesh_builders.h"

namespace mf {
namespace {

// Deterministic uniform numbers in [0, 1) on every platform (std:: distributions differ between
// libstdc++ and the libc++ of the wasm build): 64-bit LCG (Knuth's MMIX constants), top 53 bits.
struct Lcg {
  std::uint64_t s;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  }
};

// The surface of [0, 1]³ as an n×n grid of split squares per side, outward oriented.
// Lattice point (i, j, k) ∈ [0, n]³ on the surface is one shared vertex.
Mesh gridCube(int n) {
  std::map<std::tuple<int, int, int>, int> id;
  std::vector<Vec3> positions;
  auto vertex = [&](int i, int j, int k) {
    auto [it, added] = id.emplace(std::make_tuple(i, j, k), static_cast<int>(positions.size()));
    if (added) positions.push_back(Vec3(i, j, k) / n);
    return it->second;
  };
  std::vector<std::array<int, 3>> faces;
  // Side with fixed axis `a` at value c ∈ {0, n}; (u, v) the two other axes, ordered so that
  // u × v points outward.
  for (int a = 0; a < 3; ++a)
    for (int c : {0, n}) {
      int u = (a + 1) % 3, v = (a + 2) % 3;
      if (c == 0) std::swap(u, v);
      for (int p = 0; p < n; ++p)
        for (int q = 0; q < n; ++q) {
          auto at = [&](int dp, int dq) {
            std::array<int, 3> x{};
            x[a] = c;
            x[u] = p + dp;
            x[v] = q + dq;
            return vertex(x[0], x[1], x[2]);
          };
          const int v00 = at(0, 0), v10 = at(1, 0), v11 = at(1, 1), v01 = at(0, 1);
          faces.push_back({v00, v10, v11});
          faces.push_back({v00, v11, v01});
        }
    }
  return test::makeMesh(positions, faces);
}

// A cube edge of the grid: both endpoints have two coordinates in {0, 1} (on the same two axes).
bool onCrease(const Vec3& a, const Vec3& b) {
  auto extreme = [](double x) { return std::abs(x) < 1e-9 || std::abs(x - 1) < 1e-9; };
  int both = 0;
  for (int c = 0; c < 3; ++c) both += extreme(a[c]) && extreme(b[c]);
  return both >= 2;
}

struct FeatureCount {
  int crease = 0;          // feature edges on the cube's 12 edges
  int nearCrease = 0;      // other feature edges with a vertex on a crease
  int elsewhere = 0;       // feature edges away from every crease (noise fragments)
};

FeatureCount countFeatures(const Mesh& mesh, const std::vector<Vec3>& cleanPositions, const Geometry& g) {
  std::vector<bool> creaseVertex(mesh.n_vertices(), false);
  for (auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
    if (onCrease(cleanPositions[a], cleanPositions[b])) creaseVertex[a] = creaseVertex[b] = true;
  }
  FeatureCount c;
  for (auto e : mesh.edges()) {
    if (!g.feature[e.idx()]) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
    if (onCrease(cleanPositions[a], cleanPositions[b])) ++c.crease;
    else if (creaseVertex[a] || creaseVertex[b]) ++c.nearCrease;
    else ++c.elsewhere;
  }
  return c;
}

TEST(FeatureNoise, NoisyCubeKeepsItsTwelveCreasesAndDropsTheNoiseFragments) {
  // A 48×48 grid per side (h = 1/48), every vertex moved by up to 0.28 h in a random direction.
  // Moving one vertex by δ along the side's normal tilts the triangles around it by up to
  // atan(δ / (h/√2)) (its distance to the opposite edge is h/√2 or h), and two neighbours moved in
  // opposite senses fold the edge between them by the sum: up to 2·atan(0.28·√2) ≈ 43°, plus the
  // tangential parts, so about one edge in a thousand passes the 45° test, isolated or in chains of
  // 2–3 edges: total length ≤ 3·1.3 h ≈ 0.08, below the default 5 % of the diagonal √3 (0.087).
  // The creases stay at 90° ± at most 2·43° — every crease edge remains sharp, and the 12 creases
  // (48 edges each) meet at the corners in one component of length 12.
  const int n = 48;
  Mesh mesh = gridCube(n);
  std::vector<Vec3> clean;
  for (auto v : mesh.vertices()) clean.push_back(vertexPosition(mesh, v));
  Lcg rng{12345};
  const double h = 1.0 / n, amplitude = 0.28 * h;
  for (auto v : mesh.vertices()) {
    // Uniform direction on the sphere (z uniform, azimuth uniform), radius uniform in [0, amplitude].
    const double z = 2 * rng.next() - 1, phi = 2 * kPi * rng.next(), r = amplitude * rng.next();
    const double s = std::sqrt(1 - z * z);
    const Vec3 p = clean[v.idx()] + r * Vec3(s * std::cos(phi), s * std::sin(phi), z);
    mesh.set_point(v, Mesh::Point(p.x(), p.y(), p.z()));
  }

  GeometryOptions keepAll;
  keepAll.feature_min_length_rel = 0;  // HEAD's behaviour: every sharp edge is a feature
  GeometryResult all = computeGeometry(mesh, keepAll);
  ASSERT_TRUE(all.status.ok()) << all.status.message;
  const FeatureCount before = countFeatures(mesh, clean, all.geometry);

  GeometryResult filtered = computeGeometry(mesh);  // the default threshold
  ASSERT_TRUE(filtered.status.ok()) << filtered.status.message;
  test::checkCurveStructure(mesh, filtered.geometry);
  const FeatureCount after = countFeatures(mesh, clean, filtered.geometry);
  std::printf("[noisy cube] crease / near / elsewhere feature edges: keep all %d / %d / %d, default %d / %d / %d\n",
              before.crease, before.nearCrease, before.elsewhere, after.crease, after.nearCrease, after.elsewhere);

  // The noise is real: without the filter it leaves fragments away from the creases.
  ASSERT_GE(before.elsewhere, 10) << "the jitter no longer makes noise features; the test checks nothing";
  ASSERT_EQ(before.crease, 12 * n) << "the jitter broke a crease; the test checks nothing";
  // With the default, every crease edge is kept and every fragment away from the creases dropped.
  // (A noise edge touching a crease joins the crease's component and stays: that is the rule.)
  EXPECT_EQ(after.crease, 12 * n);
  EXPECT_EQ(after.elsewhere, 0);
  EXPECT_LE(after.nearCrease, before.nearCrease);
}

TEST(FeatureNoise, CleanCubeAndCapRimsKeepEveryFeatureAtTheDefault) {
  // Chains much longer than the threshold are untouched: the unit grid cube's 12 edges (total 12,
  // 6.9 diagonals) and the two rims of a capped cylinder (2πR each, 1.7 diagonals).
  Mesh cube = gridCube(6);
  GeometryResult r = computeGeometry(cube);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  int features = 0;
  for (bool f : r.geometry.feature) features += f;
  EXPECT_EQ(features, 12 * 6);
  EXPECT_EQ(r.geometry.curves.size(), 12u);

  Mesh cylinder = test::cappedCylinder(0.8, 2.0, 24, 5);
  GeometryResult c = computeGeometry(cylinder);
  ASSERT_TRUE(c.status.ok()) << c.status.message;
  features = 0;
  for (bool f : c.geometry.feature) features += f;
  EXPECT_EQ(features, 2 * 24);
}

TEST(FeatureNoise, ThresholdDropsExactlyTheChainsShorterThanItsLength) {
  // The cube's creases form one component of total length 12 (side 1, diagonal √3): kept for
  // every threshold up to 12/√3 = 6.93 diagonals; the option's range ends at 1, so always kept.
  // A capped cylinder's two rims are separate components of length 2πR = 5.03 each, diagonal
  // √(1.6² + 1.6² + 2²) = 3.02: kept at 1 (5.03 > 3.02); and a thin plate's rims of length
  // 2π·0.05 = 0.31 against a diagonal of about 3.0 (ratio 0.104) are kept at 0.1 and dropped at 0.11.
  Mesh cylinder = test::cappedCylinder(0.8, 2.0, 24, 5);
  GeometryOptions o;
  o.feature_min_length_rel = 1;
  GeometryResult c = computeGeometry(cylinder, o);
  ASSERT_TRUE(c.status.ok()) << c.status.message;
  int features = 0;
  for (bool f : c.geometry.feature) features += f;
  EXPECT_EQ(features, 2 * 24);

  // A long thin capped cylinder: R = 0.05, height 3 (diagonal √(0.1² + 0.1² + 3²) = 3.0033).
  Mesh rod = test::cappedCylinder(0.05, 3.0, 24, 30);
  GeometryResult base = computeGeometry(rod);
  ASSERT_TRUE(base.status.ok());
  const double ratio = 2 * 24 * 0.05 * std::sin(kPi / 24) / base.geometry.bboxDiagonal;  // the 24-gon's perimeter
  std::printf("[rod] rim length / diagonal = %.4f\n", ratio);
  for (double rel : {ratio * 0.99, ratio * 1.01}) {
    GeometryOptions t;
    t.feature_min_length_rel = rel;
    GeometryResult g = computeGeometry(rod, t);
    ASSERT_TRUE(g.status.ok());
    int f = 0;
    for (bool x : g.geometry.feature) f += x;
    test::checkCurveStructure(rod, g.geometry);
    EXPECT_EQ(f, rel < ratio ? 2 * 24 : 0) << "threshold " << rel;
  }
}

TEST(FeatureNoise, DefaultIsTheDesignsAndOutOfRangeIsRefused) {
  EXPECT_EQ(GeometryOptions{}.feature_min_length_rel, DesignParameters{}.feature_min_length_rel);
  Mesh cube = gridCube(2);
  for (double bad : {-0.1, 1.5, std::nan("")}) {
    GeometryOptions o;
    o.feature_min_length_rel = bad;
    GeometryResult r = computeGeometry(cube, o);
    EXPECT_EQ(r.status.code, StatusCode::InvalidInput) << bad;
    EXPECT_NE(r.status.message.find("feature_min_length_rel"), std::string::npos) << r.status.message;
  }
}

}  // namespace
}  // namespace mf
