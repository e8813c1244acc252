#include "core/mesh/validate_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>

namespace mf {

namespace {
constexpr std::size_t kNamed = 5;    // elements named in a message
constexpr std::size_t kWhere = 20;   // element ids kept in MeshProblem::where

struct Problems {
  std::vector<MeshProblem>& refused;
  std::vector<MeshProblem>& repaired;
  bool repair;
  // Records a problem: into repairs when it is repairable and repairing is on, else refused.
  void add(bool repairable, const std::string& kind, const std::string& message, std::size_t count,
           std::vector<long> where) {
    if (where.size() > kWhere) where.resize(kWhere);
    (repairable && repair ? repaired : refused).push_back({kind, message, count, std::move(where)});
  }
};

std::string joinFaces(const TriangleSoup& soup, const std::vector<long>& faces) {
  std::string s;
  for (std::size_t i = 0; i < faces.size() && i < kNamed; ++i) s += (i ? ", " : "") + describeFace(soup, faces[i]);
  if (faces.size() > kNamed) s += ", ...";
  return s;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

// One directed use of an undirected edge {lo, hi} by corner k of triangle t.
struct EdgeUse {
  int lo, hi, t;
  std::uint8_t k;      // the edge runs from corner k to corner k+1 of t
  bool forward;        // true when that direction is lo -> hi
};
}  // namespace

ValidateMeshResult validateMesh(const TriangleSoup& soup, const LoadMeshOptions& options) {
  ValidateMeshResult r;
  Problems P{r.problems, r.repairs, options.repair};
  const long nv = static_cast<long>(soup.positions.size());
  const std::size_t nt = soup.triangles.size();
  auto refuseIfAny = [&]() {
    if (r.problems.empty()) return false;
    const MeshProblem& p = r.problems.front();
    r.status = Status::invalid(p.kind + ": " + p.message);
    return true;
  };

  // Vertex and triangle ids are int from here on (a mesh that fits in wasm memory has far fewer).
  if (nv > std::numeric_limits<int>::max() / 4 || nt > static_cast<std::size_t>(std::numeric_limits<int>::max() / 4)) {
    P.add(false, "parse_error", "too many vertices or triangles (" + std::to_string(nv) + ", " + std::to_string(nt) + ")",
          0, {});
    refuseIfAny();
    return r;
  }

  // ---- refusals that make any further check meaningless
  std::vector<long> bad;
  for (long v = 0; v < nv; ++v)
    if (!soup.positions[v].allFinite()) bad.push_back(v);
  if (!bad.empty()) {
    std::string names;
    for (std::size_t i = 0; i < bad.size() && i < kNamed; ++i) names += (i ? ", " : "") + std::to_string(bad[i]);
    P.add(false, "nonfinite_coordinate",
          std::to_string(bad.size()) + " vertex(es) with a NaN or Inf coordinate (vertex " + names +
              (bad.size() > kNamed ? ", ..." : "") + "; 0-based)",
          bad.size(), bad);
  }
  std::vector<long> badFaces;
  for (std::size_t t = 0; t < nt; ++t)
    for (long v : soup.triangles[t])
      if (v < 0 || v >= nv) {
        if (badFaces.empty() || badFaces.back() != soup.triangleFace[t]) badFaces.push_back(soup.triangleFace[t]);
        break;
      }
  if (!badFaces.empty())
    P.add(false, "bad_index",
          std::to_string(badFaces.size()) + " face(s) refer to a vertex that does not exist (" +
              std::to_string(nv) + " vertices): " + joinFaces(soup, badFaces),
          badFaces.size(), badFaces);
  if (refuseIfAny()) return r;

  // ---- bounding box of the referenced vertices
  std::vector<char> referenced(nv, 0);
  for (const auto& tri : soup.triangles)
    for (long v : tri) referenced[v] = 1;
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (long v = 0; v < nv; ++v)
    if (referenced[v]) {
      lo = lo.cwiseMin(soup.positions[v]);
      hi = hi.cwiseMax(soup.positions[v]);
    }
  r.bbox_diagonal = nt ? (hi - lo).norm() : 0.0;

  // ---- degenerate and duplicate triangles
  const double minArea = options.degenerate_area_rel * r.bbox_diagonal * r.bbox_diagonal;
  std::vector<char> keep(nt, 1);
  std::vector<long> degenerate;
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& f = soup.triangles[t];
    const Vec3 &a = soup.positions[f[0]], &b = soup.positions[f[1]], &c = soup.positions[f[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || !(area > minArea)) {
      keep[t] = 0;
      degenerate.push_back(static_cast<long>(t));
    }
  }
  if (!degenerate.empty()) {
    std::vector<long> faces;
    for (long t : degenerate) faces.push_back(soup.triangleFace[t]);
    P.add(true, "degenerate_face",
          std::to_string(degenerate.size()) + " degenerate triangle(s) (repeated vertex or area <= " +
              formatNumber(options.degenerate_area_rel) + " * diagonal^2) removed: " + joinFaces(soup, faces),
          degenerate.size(), faces);
  }
  {
    std::vector<std::pair<std::array<long, 3>, long>> sorted;
    sorted.reserve(nt);
    for (std::size_t t = 0; t < nt; ++t)
      if (keep[t]) {
        auto k = soup.triangles[t];
        std::sort(k.begin(), k.end());
        sorted.push_back({k, static_cast<long>(t)});
      }
    std::sort(sorted.begin(), sorted.end());
    std::vector<long> dup;
    for (std::size_t i = 1; i < sorted.size(); ++i)
      if (sorted[i].first == sorted[i - 1].first) {
        keep[sorted[i].second] = 0;
        dup.push_back(soup.triangleFace[sorted[i].second]);
      }
    if (!dup.empty()) {
      std::sort(dup.begin(), dup.end());
      P.add(true, "duplicate_face",
            std::to_string(dup.size()) + " duplicate face(s) (same three vertices as an earlier face) removed: " +
                joinFaces(soup, dup),
            dup.size(), dup);
    }
  }
  if (refuseIfAny()) return r;
  std::vector<int> kept;  // soup triangle indices still in
  for (std::size_t t = 0; t < nt; ++t)
    if (keep[t]) kept.push_back(static_cast<int>(t));
  if (kept.empty()) {
    P.add(false, "empty", nt ? "no face is left after removing degenerate and duplicate faces" : "the file holds no faces",
          0, {});
    refuseIfAny();
    return r;
  }
  const int T = static_cast<int>(kept.size());
  auto tri = [&](int i) -> const std::array<long, 3>& { return soup.triangles[kept[i]]; };

  // ---- edges: every undirected edge and the triangles using it
  std::vector<EdgeUse> uses;
  uses.reserve(3 * static_cast<std::size_t>(T));
  for (int i = 0; i < T; ++i)
    for (std::uint8_t k = 0; k < 3; ++k) {
      int a = static_cast<int>(tri(i)[k]), b = static_cast<int>(tri(i)[(k + 1) % 3]);
      uses.push_back({std::min(a, b), std::max(a, b), i, k, a < b});
    }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.t < y.t;
  });
  // neighbour[3 i + k]: triangle across edge k of triangle i (-1 on the boundary)
  std::vector<int> neighbour(3 * static_cast<std::size_t>(T), -1);
  std::vector<char> sameDirection(3 * static_cast<std::size_t>(T), 0);
  std::size_t nonmanifoldEdges = 0;
  std::string edgeNames;
  std::vector<long> edgeWhere;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    if (j - i > 2) {
      if (nonmanifoldEdges < kNamed)
        edgeNames += (nonmanifoldEdges ? ", " : "") + std::to_string(uses[i].lo) + "-" + std::to_string(uses[i].hi) +
                     " (" + std::to_string(j - i) + " faces)";
      if (edgeWhere.size() < kWhere) {
        edgeWhere.push_back(uses[i].lo);
        edgeWhere.push_back(uses[i].hi);
      }
      ++nonmanifoldEdges;
    } else if (j - i == 2) {
      const EdgeUse &x = uses[i], &y = uses[i + 1];
      neighbour[3 * x.t + x.k] = y.t;
      neighbour[3 * y.t + y.k] = x.t;
      sameDirection[3 * x.t + x.k] = sameDirection[3 * y.t + y.k] = x.forward == y.forward;
    }
    i = j;
  }
  if (nonmanifoldEdges)
    P.add(false, "nonmanifold_edge",
          std::to_string(nonmanifoldEdges) + " non-manifold edge(s) with more than two faces; vertex pairs (0-based): " +
              edgeNames + (nonmanifoldEdges > kNamed ? ", ..." : ""),
          nonmanifoldEdges, edgeWhere);
  if (refuseIfAny()) return r;

  // ---- vertices: the corners around a vertex must form one fan
  {
    UnionFind fans(3 * static_cast<std::size_t>(T));
    for (int i = 0; i < T; ++i)
      for (int k = 0; k < 3; ++k) {
        int j = neighbour[3 * i + k];
        if (j < i) continue;
        // edge k of i runs corner k -> k+1; find the matching corners of j by vertex id
        for (int e : {k, (k + 1) % 3}) {
          long v = tri(i)[e];
          for (int m = 0; m < 3; ++m)
            if (tri(j)[m] == v) fans.unite(3 * i + e, 3 * j + m);
        }
      }
    std::vector<int> fanOf(nv, -1);
    std::vector<char> flagged(nv, 0);
    std::vector<long> badVertices;
    for (int i = 0; i < T; ++i)
      for (int k = 0; k < 3; ++k) {
        long v = tri(i)[k];
        int root = fans.find(3 * i + k);
        if (fanOf[v] < 0) fanOf[v] = root;
        else if (fanOf[v] != root && !flagged[v]) {
          flagged[v] = 1;
          badVertices.push_back(v);
        }
      }
    if (!badVertices.empty()) {
      std::sort(badVertices.begin(), badVertices.end());
      std::string names;
      for (std::size_t i = 0; i < badVertices.size() && i < kNamed; ++i)
        names += (i ? ", " : "") + std::to_string(badVertices[i]);
      P.add(false, "nonmanifold_vertex",
            std::to_string(badVertices.size()) + " non-manifold vertex(es) whose faces form more than one fan (vertex " +
                names + (badVertices.size() > kNamed ? ", ..." : "") + "; 0-based)",
            badVertices.size(), badVertices);
    }
  }
  if (refuseIfAny()) return r;

  // ---- orientation: breadth-first over each component, flipping to agree with its first face
  std::vector<signed char> flip(T, -1);  // -1 unvisited, 0 keep, 1 flip
  std::vector<int> queue;
  std::vector<long> flipped;
  long conflictFace = -1;
  for (int s = 0; s < T && conflictFace < 0; ++s) {
    if (flip[s] >= 0) continue;
    flip[s] = 0;
    queue.assign(1, s);
    for (std::size_t q = 0; q < queue.size() && conflictFace < 0; ++q) {
      int i = queue[q];
      for (int k = 0; k < 3; ++k) {
        int j = neighbour[3 * i + k];
        if (j < 0) continue;
        signed char want = static_cast<signed char>(flip[i] ^ sameDirection[3 * i + k]);
        if (flip[j] < 0) {
          flip[j] = want;
          queue.push_back(j);
        } else if (flip[j] != want) {
          conflictFace = soup.triangleFace[kept[j]];
          break;
        }
      }
    }
  }
  if (conflictFace >= 0) {
    P.add(false, "nonorientable",
          "no consistent orientation exists (e.g. a Moebius strip); the conflict closes at " +
              describeFace(soup, conflictFace),
          1, {conflictFace});
    refuseIfAny();
    return r;
  }
  for (int i = 0; i < T; ++i)
    if (flip[i]) flipped.push_back(soup.triangleFace[kept[i]]);
  if (!flipped.empty())
    P.add(true, "inconsistent_orientation",
          std::to_string(flipped.size()) + " face(s) flipped to agree with their component's first face: " +
              joinFaces(soup, flipped),
          flipped.size(), flipped);

  // ---- unreferenced vertices: compact
  std::vector<int> newIndex(nv, -1);
  for (int i = 0; i < T; ++i)
    for (long v : tri(i)) newIndex[v] = 0;
  std::vector<long> unreferenced;
  for (long v = 0; v < nv; ++v) {
    if (newIndex[v] < 0) {
      unreferenced.push_back(v);
      continue;
    }
    newIndex[v] = static_cast<int>(r.positions.size());
    r.positions.push_back(soup.positions[v]);
    r.inputVertex.push_back(v);
  }
  if (!unreferenced.empty()) {
    std::string names;
    for (std::size_t i = 0; i < unreferenced.size() && i < kNamed; ++i)
      names += (i ? ", " : "") + std::to_string(unreferenced[i]);
    P.add(true, "unreferenced_vertex",
          std::to_string(unreferenced.size()) + " vertex(es) used by no face removed (vertex " + names +
              (unreferenced.size() > kNamed ? ", ..." : "") + "; 0-based)",
          unreferenced.size(), unreferenced);
  }
  if (refuseIfAny()) return r;
  r.triangles.resize(T);
  r.inputTriangle.resize(T);
  for (int i = 0; i < T; ++i) {
    const auto& f = tri(i);
    r.triangles[i] = {newIndex[f[0]], newIndex[f[1]], newIndex[f[2]]};
    if (flip[i]) std::swap(r.triangles[i][1], r.triangles[i][2]);
    r.inputTriangle[i] = kept[i];
  }
  return r;
}

}  // namespace mf
