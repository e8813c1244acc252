// surfaceTopology: the Euler characteristic V − E + F and the boundary loops of a polygon mesh given
// by its faces' vertex ids (any ids; only the vertices some face uses count). Boundary loops are the
// connected components of the edges exactly one face uses (two loops through one vertex count once).
// Used for the quads in the extraction's topology check (quadTopologyProblems; the input mesh's own
// counts are meshTopology's, core/mesh/mesh_topology.h) and by the hole repair, which must keep the
// input's topology (repair_quad_holes.h, 3b).
#pragma once
#include <algorithm>
#include <numeric>
#include <utility>
#include <vector>

namespace mf {

struct SurfaceTopology {
  long euler = 0;
  int boundaryLoops = 0;
};

template <class Faces>
SurfaceTopology surfaceTopology(const Faces& faces) {
  std::vector<int> verts;
  std::vector<std::pair<int, int>> edges;
  for (const auto& f : faces)
    for (std::size_t k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      verts.push_back(a);
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  std::sort(edges.begin(), edges.end());
  auto index = [&](int v) { return static_cast<int>(std::lower_bound(verts.begin(), verts.end(), v) - verts.begin()); };
  std::vector<int> parent(verts.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> onBoundary(verts.size(), 0);
  long distinct = 0;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    ++distinct;
    if (j - i == 1) {
      const int a = index(edges[i].first), b = index(edges[i].second);
      onBoundary[a] = onBoundary[b] = 1;
      parent[find(a)] = find(b);
    }
    i = j;
  }
  SurfaceTopology t;
  for (std::size_t v = 0; v < verts.size(); ++v)
    t.boundaryLoops += onBoundary[v] && find(static_cast<int>(v)) == static_cast<int>(v);
  t.euler = static_cast<long>(verts.size()) - distinct + static_cast<long>(faces.size());
  return t;
}

}  // namespace mf
