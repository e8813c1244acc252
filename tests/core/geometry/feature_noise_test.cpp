// Feature detection on noisy input (GeometryOptions::feature_min_length_rel, the crease rule of
// feature_curves.h): a scanned-looking cube keeps its 12 creases and loses the noise fragments,
// also those touching a crease; a long connected network of short pieces is dropped; short
// edges between two long creases stay; of two creases along a slit of sliver triangles one stays
// (the twin rule); the option's default is the design's; out-of-range values are refused.
#include <gtest/gtest.h>

#include <algorithm>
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
  ASSERT_GE(before.nearCrease, 1) << "no noise edge touches a crease; the spur check below checks nothing";
  // With the default, every crease edge is kept and every fragment dropped: those away from the
  // creases, and the spurs touching a crease (1–3 edges, ≤ 0.08 < 5 % of the diagonal, meeting a
  // crease at one end only; the component rule before the crease rule kept them with the crease).
  EXPECT_EQ(after.crease, 12 * n);
  EXPECT_EQ(after.elsewhere, 0);
  EXPECT_EQ(after.nearCrease, 0);
}

// Union-find over feature edges: the longest connected set of them (total length).
double longestFeatureComponent(const Mesh& mesh, const Geometry& g) {
  std::vector<int> parent(mesh.n_vertices());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (auto e : mesh.edges())
    if (g.feature[e.idx()]) {
      const auto h = mesh.halfedge_handle(e, 0);
      parent[root(mesh.from_vertex_handle(h).idx())] = root(mesh.to_vertex_handle(h).idx());
    }
  std::vector<double> length(mesh.n_vertices(), 0);
  double longest = 0;
  for (auto e : mesh.edges())
    if (g.feature[e.idx()]) {
      const int r = root(mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx());
      length[r] += g.length[e.idx()];
      longest = std::max(longest, length[r]);
    }
  return longest;
}

int featureCount(const Geometry& g) {
  int n = 0;
  for (bool f : g.feature) n += f;
  return n;
}

TEST(FeatureNoise, LongNetworkOfShortPiecesIsDropped) {
  // A unit square grid (80×80 squares, h = 1/80, diagonal √2) with a row of spikes of height 2h
  // at the grid points (2k, 2k), k = 2..37. Such a point has valence 8 and its 8 triangles form
  // 4 coplanar pairs: a square pyramid over [−h, h]² whose faces have normals (±2, 0, 1)/√5 and
  // (0, ±2, 1)/√5, so its 8 rim edges fold by acos(1/√5) = 63° and its 4 diagonal ridges by
  // acos(1/5) = 78°: 12 sharp edges per spike. Neighbouring rims share a corner vertex, so they
  // form one connected network of 36 · (8h + 4√6 h) = 7.9 = 5.6 diagonals: the connected-component
  // rule kept all of it. Its pieces are short: a rim is a square turning by 90° at its corners,
  // and at a shared corner only the two straight continuations join (two rim sides; a ridge
  // meets everything else there at turns ≥ 109°), into creases of at most 4h = 0.05 = 3.5 % of
  // the diagonal; a ridge alone is √6 h = 2.2 %; all below the default 5 %. The network is what
  // a scan's noise looks like (dragon: networks up to 1.3 diagonals, pieces between junctions of
  // median 0.7 %), so none of it is a feature.
  const int n = 80;
  Mesh mesh = test::planarGrid(1, 1, n, n);
  const double h = 1.0 / n;
  for (int k = 2; k <= 37; ++k) {
    const auto v = mesh.vertex_handle(2 * k * (n + 1) + 2 * k);
    ASSERT_EQ(mesh.valence(v), 8u);
    auto p = mesh.point(v);
    p[2] = 2 * h;
    mesh.set_point(v, p);
  }
  GeometryOptions keepAll;
  keepAll.feature_min_length_rel = 0;
  GeometryResult all = computeGeometry(mesh, keepAll);
  ASSERT_TRUE(all.status.ok()) << all.status.message;
  const double network = longestFeatureComponent(mesh, all.geometry) / all.geometry.bboxDiagonal;
  std::printf("[spikes] sharp edges %d, longest connected network %.2f diagonals\n", featureCount(all.geometry), network);
  ASSERT_EQ(featureCount(all.geometry), 36 * 12) << "the spikes no longer make exactly their rims and ridges sharp";
  ASSERT_GT(network, 2.0) << "the rims no longer form one long network; the test checks nothing";

  GeometryResult filtered = computeGeometry(mesh);
  ASSERT_TRUE(filtered.status.ok()) << filtered.status.message;
  test::checkCurveStructure(mesh, filtered.geometry);
  EXPECT_EQ(featureCount(filtered.geometry), 0);
}

TEST(FeatureNoise, ShortEdgesBetweenTwoLongCreasesAreKept) {
  // A thin box 1 × 1 × 0.03 (the grid cube squashed in z): its 4 vertical edges are 0.03 long,
  // 2.1 % of the diagonal √2.0009, below the default 5 %, and each turns by 90° into the rims
  // at both ends, so it is no part of a longer crease. But both its ends meet a long crease (the
  // rims' sides, 1 = 71 % of the diagonal): like fandisk's short step edges, it is kept.
  const int n = 4;
  Mesh box = gridCube(n);
  for (auto v : box.vertices()) {
    auto p = box.point(v);
    p[2] *= 0.03;
    box.set_point(v, p);
  }
  GeometryResult r = computeGeometry(box);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(featureCount(r.geometry), 12 * n);
  EXPECT_EQ(r.geometry.curves.size(), 12u);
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
  // A rim of a capped cylinder is one closed crease without corner (the 24-gon turns by 15° at
  // each vertex, below the 45° corner angle). Two rims of length 2πR = 5.03 each against a
  // diagonal √(1.6² + 1.6² + 2²) = 3.02: kept at 1 (5.03 > 3.02); and a thin rod's rims of length
  // 2π·0.05 = 0.31 against a diagonal of about 3.0 (ratio 0.104) are kept just below the ratio
  // and dropped just above it.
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

// A roof z = −2|y| over x ∈ [0, n] whose ridge is a slit: the ridge vertices r_i = (i, 0, 0), and
// between each two a vertex m_i = (i + ½, width, 0) beside it, each a flat triangle (r_i, m_i,
// r_i+1) between the left slope (on the ridge edges) and the right one (on r_i m_i r_i+1). Both
// folds turn by 63.4° (> 45°), so the ridge and the path through the m_i are two sharp chains
// between each pair of ridge vertices: the left slope is −2|y|, the right one −2(y − width) from
// the m_i outward (its far row at y = 1).
Mesh slitRoof(int n, double width) {
  std::vector<Vec3> positions;
  std::vector<std::array<int, 3>> faces;
  std::vector<int> left, ridge, mid, right;
  for (int i = 0; i <= n; ++i) {
    left.push_back(static_cast<int>(positions.size())), positions.push_back(Vec3(i, -1, -2));
    ridge.push_back(static_cast<int>(positions.size())), positions.push_back(Vec3(i, 0, 0));
    right.push_back(static_cast<int>(positions.size())), positions.push_back(Vec3(i, 1, -2 * (1 - width)));
  }
  for (int i = 0; i < n; ++i) mid.push_back(static_cast<int>(positions.size())), positions.push_back(Vec3(i + 0.5, width, 0));
  for (int i = 0; i < n; ++i) {
    faces.push_back({left[i], left[i + 1], ridge[i + 1]});  // the left slope, up to the ridge
    faces.push_back({left[i], ridge[i + 1], ridge[i]});
    faces.push_back({ridge[i], ridge[i + 1], mid[i]});  // the slit's triangle
    faces.push_back({ridge[i], mid[i], right[i]});      // the right slope, from r_i m_i r_i+1 down
    faces.push_back({mid[i], right[i + 1], right[i]});
    faces.push_back({mid[i], ridge[i + 1], right[i + 1]});
  }
  return test::makeMesh(positions, faces);
}

TEST(FeatureNoise, ASlitOfTwinCreasesKeepsOneOfThem) {
  // The slit 1 % of its chains' length wide (camelhead's mouth: sliver triangles between creases
  // 0.02–0.04 % of the diagonal apart, 1–2 % of their length): one crease of n ridge edges is
  // left, one curve from end to end. 30 % wide (a strip a quad mesh can hold): both stay, split
  // at every ridge vertex where they meet.
  const int n = 4;
  for (double width : {0.01, 0.3}) {
    Mesh roof = slitRoof(n, width);
    GeometryOptions all;
    all.feature_min_length_rel = 0;  // every sharp edge, no rule
    GeometryResult every = computeGeometry(roof, all);
    ASSERT_TRUE(every.status.ok()) << every.status.message;
    auto onSlit = [&](const Geometry& g) {  // sharp edges of the ridge and of the path through the m_i
      int count = 0;
      for (auto e : roof.edges()) {
        const auto h = roof.halfedge_handle(e, 0);
        const auto a = roof.point(roof.from_vertex_handle(h)), b = roof.point(roof.to_vertex_handle(h));
        count += g.feature[e.idx()] && a[2] == 0 && b[2] == 0;  // the slit's vertices are the ones at z = 0
      }
      return count;
    };
    EXPECT_EQ(onSlit(every.geometry), 3 * n) << width;  // both chains are sharp

    GeometryResult r = computeGeometry(roof);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    test::checkCurveStructure(roof, r.geometry);
    std::vector<const FeatureCurve*> creases;
    for (const FeatureCurve& c : r.geometry.curves)
      if (!c.boundary) creases.push_back(&c);
    if (width < 0.05) {
      EXPECT_EQ(featureCount(r.geometry), n);
      EXPECT_EQ(featureCount(every.geometry), 3 * n);
      ASSERT_EQ(creases.size(), 1u);
      EXPECT_EQ(creases[0]->halfedges.size(), static_cast<std::size_t>(n));
      for (int h : creases[0]->halfedges)  // the ridge itself: the shorter of each pair
        EXPECT_LT(std::abs(roof.point(roof.to_vertex_handle(roof.halfedge_handle(h)))[1]), 1e-12);
    } else {
      EXPECT_EQ(onSlit(r.geometry), 3 * n);  // (the wide slit also kinks the right slope at the r_i)
      EXPECT_EQ(featureCount(r.geometry), featureCount(every.geometry));
    }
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
