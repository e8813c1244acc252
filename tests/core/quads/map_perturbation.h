// Perturbing an integer-grid map far below the grid spacing, and comparing the quad meshes two maps
// give (the extraction-stability experiment: extraction must depend continuously on the map).
//
// perturbMap moves every vertex's uv by a random offset of length `size` (grid cells), the same
// point of the surface in every chart that holds it: around a vertex the offset is carried from face
// to face by the rotation of the transition of the edge crossed (SeamlessMap, seamless_map.h), so
// uv_f1 = Rot(r_e)·uv_f0 + t_e still holds on every edge (quarter turns are exact; the sums round
// to |uv|·ε). Vertices whose fan of transitions composes to a rotation (the singular ones, which sit
// on integer points) are not moved: no offset is the same point in all of their charts.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/extract_quads.h"
#include "core/quads/seamless_map.h"

namespace mf::test {

inline SeamlessMap perturbMap(const Mesh& mesh, const SeamlessMap& map, double size, unsigned seed,
                              int* unmovedVertices = nullptr) {
  SeamlessMap out = map;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * 3.14159265358979323846);
  auto carry = [&](Mesh::EdgeHandle e, int from, const Vec2& d) {
    return directionAcrossEdge(map, e.idx(), from == mesh.face_handle(mesh.halfedge_handle(e, 0)).idx(), d);
  };
  int unmoved = 0;
  for (auto v : mesh.vertices()) {
    const double a = angle(rng);
    std::map<int, Vec2> offset;  // face → the offset in its chart
    std::vector<int> stack;
    for (auto f : mesh.vf_range(v)) {
      offset[f.idx()] = size * Vec2(std::cos(a), std::sin(a));
      stack.push_back(f.idx());
      break;
    }
    bool consistent = true;
    while (!stack.empty() && consistent) {
      const int f = stack.back();
      stack.pop_back();
      for (auto h : mesh.fh_range(Mesh::FaceHandle(f))) {
        if (mesh.from_vertex_handle(h) != v && mesh.to_vertex_handle(h) != v) continue;
        auto opp = mesh.opposite_halfedge_handle(h);
        if (mesh.is_boundary(opp)) continue;
        const int g = mesh.face_handle(opp).idx();
        const Vec2 d = carry(mesh.edge_handle(h), f, offset[f]);
        auto it = offset.find(g);
        if (it == offset.end()) offset[g] = d, stack.push_back(g);
        else if (it->second != d) consistent = false;  // exact: quarter turns of the same numbers
      }
    }
    if (!consistent) {
      ++unmoved;
      continue;
    }
    for (const auto& [f, d] : offset) {
      auto c = faceCorners(mesh, Mesh::FaceHandle(f));
      for (int k = 0; k < 3; ++k)
        if (c[k] == v.idx()) out.uv[f][k] += d;
    }
  }
  if (unmovedVertices) *unmovedVertices = unmoved;
  return out;
}

// What two extractions of (nearly) the same map have in common. Quad vertices are matched by
// position (within `tol`, a length), quads by their matched corners (up to rotation).
struct ExtractionDifference {
  bool sameCounts = true;            // grid points, quads, repairs (regions and their quads), problem kinds/counts
  std::size_t unmatchedVertices = 0; // vertices of b no vertex of a is within tol of
  std::size_t quadsOnlyInA = 0, quadsOnlyInB = 0;
  std::string summary;               // the counts that differ
};

inline std::string problemCounts(const std::vector<QuadProblem>& ps) {
  std::map<std::string, std::size_t> byKind;
  for (const QuadProblem& p : ps) byKind[p.kind] += p.count;
  std::string s;
  for (const auto& [k, n] : byKind) s += (s.empty() ? "" : ",") + k + ":" + std::to_string(n);
  return s.empty() ? "-" : s;
}

inline ExtractionDifference compareExtractions(const QuadExtractionResult& a, const QuadExtractionResult& b, double tol) {
  ExtractionDifference d;
  auto note = [&](const std::string& what, const std::string& x, const std::string& y) {
    if (x == y) return;
    d.sameCounts = false;
    d.summary += what + " " + x + " -> " + y + "; ";
  };
  std::size_t filledA = 0, filledB = 0;
  for (const QuadProblem& p : a.repairs) filledA += p.quadsFilled;
  for (const QuadProblem& p : b.repairs) filledB += p.quadsFilled;
  note("grid points", std::to_string(a.gridPoints), std::to_string(b.gridPoints));
  note("quads", std::to_string(a.quads.quads.size()), std::to_string(b.quads.quads.size()));
  note("repairs", std::to_string(a.repairs.size()) + " (" + std::to_string(filledA) + ")",
       std::to_string(b.repairs.size()) + " (" + std::to_string(filledB) + ")");
  note("map problems", problemCounts(a.mapProblems), problemCounts(b.mapProblems));
  note("problems", problemCounts(a.problems), problemCounts(b.problems));
  // Match b's vertices to a's through a hash of cells of size tol (the 27 cells around).
  using Key = std::tuple<long, long, long>;
  auto key = [&](const Vec3& p) {
    return Key{std::lround(std::floor(p.x() / tol)), std::lround(std::floor(p.y() / tol)), std::lround(std::floor(p.z() / tol))};
  };
  std::multimap<Key, int> cells;
  for (std::size_t i = 0; i < a.quads.positions.size(); ++i) cells.emplace(key(a.quads.positions[i]), static_cast<int>(i));
  std::vector<int> toA(b.quads.positions.size(), -1);
  for (std::size_t i = 0; i < b.quads.positions.size(); ++i) {
    const Vec3& p = b.quads.positions[i];
    auto [x, y, z] = key(p);
    double best = tol;
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          auto range = cells.equal_range(Key{x + dx, y + dy, z + dz});
          for (auto it = range.first; it != range.second; ++it) {
            const double dist = (a.quads.positions[it->second] - p).norm();
            if (dist <= best) best = dist, toA[i] = it->second;
          }
        }
  }
  auto canonical = [](std::array<int, 4> q) {
    std::rotate(q.begin(), std::min_element(q.begin(), q.end()), q.end());
    return q;
  };
  std::set<std::array<int, 4>> quadsA, quadsB;
  for (const auto& q : a.quads.quads) quadsA.insert(canonical(q));
  std::set<int> usedB;
  for (const auto& q : b.quads.quads) {
    std::array<int, 4> m;
    for (int k = 0; k < 4; ++k) m[k] = toA[q[k]], usedB.insert(q[k]);
    quadsB.insert(canonical(m));
  }
  for (int v : usedB) d.unmatchedVertices += toA[v] < 0;
  for (const auto& q : quadsA) d.quadsOnlyInA += !quadsB.count(q);
  for (const auto& q : quadsB) d.quadsOnlyInB += !quadsA.count(q);
  if (d.quadsOnlyInA || d.quadsOnlyInB)
    d.summary += "connectivity: " + std::to_string(d.quadsOnlyInA) + " quads only before, " +
                 std::to_string(d.quadsOnlyInB) + " only after; ";
  return d;
}

inline bool identical(const ExtractionDifference& d) {
  return d.sameCounts && d.unmatchedVertices == 0 && d.quadsOnlyInA == 0 && d.quadsOnlyInB == 0;
}

}  // namespace mf::test
