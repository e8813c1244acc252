// Meshes built in code for the field tests, and small helpers shared by the field test files.
#pragma once
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <string>
#include <vector>

#include "core/common/types.h"
#include "core/mesh/mesh.h"

namespace mf::test {

// The unit square [0,1]² in the plane z = 0, an n×n grid of squares each split along one diagonal
// (alternating, so the mesh has no preferred direction), counter-clockwise faces (normal +z).
inline Mesh flatSquare(int n) {
  Mesh mesh;
  std::vector<Mesh::VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(mesh.add_vertex(Mesh::Point(double(i) / n, double(j) / n, 0)));
  auto at = [&](int i, int j) { return v[j * (n + 1) + i]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if ((i + j) % 2 == 0) {
        mesh.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
        mesh.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
      } else {
        mesh.add_face(at(i, j), at(i + 1, j), at(i, j + 1));
        mesh.add_face(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
      }
    }
  return mesh;
}

// A closed octahedron subdivided `levels` times and projected to the unit sphere (χ = 2).
inline Mesh sphere(int levels) {
  std::vector<Vec3> P = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<std::array<int, 3>> T = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                       {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < levels; ++l) {
    std::vector<std::array<int, 3>> next;
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      P.push_back((P[a] + P[b]).normalized());
      mid[key] = int(P.size()) - 1;
      return int(P.size()) - 1;
    };
    for (auto& t : T) {
      int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.push_back({t[0], a, c});
      next.push_back({a, t[1], b});
      next.push_back({c, b, t[2]});
      next.push_back({a, b, c});
    }
    T = next;
  }
  Mesh mesh;
  std::vector<Mesh::VertexHandle> v;
  for (auto& p : P) v.push_back(mesh.add_vertex(Mesh::Point(p.x(), p.y(), p.z())));
  for (auto& t : T) mesh.add_face(v[t[0]], v[t[1]], v[t[2]]);
  return mesh;
}

inline long eulerCharacteristic(const Mesh& mesh) {
  return long(mesh.n_vertices()) - long(mesh.n_edges()) + long(mesh.n_faces());
}

}  // namespace mf::test
