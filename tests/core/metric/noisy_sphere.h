// A scanned-looking sphere for the automatic-constraint tests (metric and pipeline suites): an
// icosahedron subdivided `level` times (20·4^level faces), projected onto the sphere of radius R,
// then every vertex moved along its radius by a uniform random amount in [−noise·h, noise·h],
// h the mean edge length. Deterministic on every platform (own generator, no std:: distributions,
// which differ between libstdc++ and the wasm build's libc++).
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "core/common/types.h"
#include "core/mesh/mesh.h"

namespace mf::test {

inline Mesh noisySphere(double R, int level, double noise, std::uint64_t seed = 7) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (Vec3& x : p) x.normalize();
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back((p[a] + p[b]).normalized());
      return mid[key] = static_cast<int>(p.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& [a, b, c] : f) {
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f.swap(g);
  }
  // Mean edge length of the unit sphere mesh: each edge is seen by two faces.
  double sum = 0;
  for (const auto& [a, b, c] : f) sum += (p[a] - p[b]).norm() + (p[b] - p[c]).norm() + (p[c] - p[a]).norm();
  const double h = R * sum / (3.0 * f.size());
  std::uint64_t s = seed;
  auto uniform = [&s] {  // 64-bit LCG (Knuth's MMIX constants), top 53 bits → [0, 1)
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  Mesh mesh;
  std::vector<Mesh::VertexHandle> v;
  for (const Vec3& x : p) {
    const Vec3 y = (R + noise * h * (2 * uniform() - 1)) * x;
    v.push_back(mesh.add_vertex(Mesh::Point(y.x(), y.y(), y.z())));
  }
  for (const auto& [a, b, c] : f) mesh.add_face(v[a], v[b], v[c]);
  return mesh;
}

}  // namespace mf::test
