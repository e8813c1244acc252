#include "core/quads/repair_quad_holes.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <unordered_map>

#include "core/quads/extract_quads.h"

namespace mf {

namespace {

// A kept quad must be clearly positive: the OBJ export writes 9 significant digits, which moves a
// corner's sine by ~1e-8 relative; 1e-3 leaves room for that and for the checker's own normal.
constexpr double kMinKeptJacobian = 1e-3;
// A filled quad is accepted above this (sin 3°): positive with a margin, reachable on curved holes.
constexpr double kMinFillJacobian = 0.05;
// Polygons up to this size try chords from every corner; larger ones from their flattest quarter
// of this many corners (runtime).
constexpr int kAllChordsUpTo = 40;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double ccwAngle(const Vec2& from, const Vec2& to) {
  double a = std::atan2(cross2(from, to), from.dot(to));
  return a < 0 ? a + 2 * kPi : a;
}

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  Vec3 bp = p - b;
  double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  Vec3 cp = p - c;
  double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Do segments ab and cd cross at a point interior to both (touching at endpoints does not count)?
bool segmentsCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a), d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// How good a quad corner of angle a is for a split: 1 at 90°, falling to 0 at 0° and to 0.5 at 180°.
double splitAngleQuality(double a) {
  if (a <= 0) return 0;
  if (a <= kPi / 2) return std::sin(a);
  if (a <= kPi) return 1 - 0.5 * (a - kPi / 2) / (kPi / 2);
  return 0.25;
}

// A piece of the input boundary a hole must get back: the polyline from one kept vertex to the
// next (exclusive), with the input face of each point and whether it is a corner.
struct BoundaryChain {
  std::vector<Vec3> pts;        // from the chain end a … to the chain start s (both included)
  std::vector<int> faces;
  std::vector<char> corner;     // pts' ends count as corners
};

struct Hole {
  std::vector<int> verts;       // loop in hole orientation (the hole lies on the left, like a face); -1-c: chain c
  std::vector<BoundaryChain> chains;
  bool touchesBoundary = false; // part of the loop was walked on the input boundary
  std::vector<int> cornerVerts; // loop vertices that are kept quad vertices
};

class Repairer {
 public:
  Repairer(const Mesh& mesh, const Geometry& geo, const QuadDraft& d, const RepairQuadHolesOptions& o)
      : mesh_(mesh), geo_(geo), d_(d), opt_(o) {}

  RepairQuadHolesResult run() {
    RepairQuadHolesResult result;
    const int nQ = static_cast<int>(d_.quads.size());
    removed_.assign(nQ, 0);
    inputComponents();
    seedRemoval();
    for (int q = 0; q < nQ; ++q)
      if (!removed_[q] && minJacobian(d_.positions, d_.quads[q], surfaceNormalOf(d_.sourceFace, d_.quads[q])) <= kMinKeptJacobian)
        removed_[q] = 1, invertedKept_.push_back(q);
    const std::vector<char> removedAtStart = removed_;


    std::vector<std::vector<std::array<int, 4>>> fills;
    std::vector<Hole> holes;
    bool done = false;
    for (int round = 0; round < opt_.max_rounds && !done; ++round) {
      positions_ = d_.positions;
      sourceFace_ = d_.sourceFace;
      if (removeIslands()) continue;
      if (removeNonManifold()) continue;
      holes.clear();
      std::vector<int> pinched, grow;
      if (!findHoles(holes, pinched)) {
        for (int v : pinched) removeAround(v);
        continue;
      }
      if (mergeOddHoles(holes)) continue;
      fills.assign(holes.size(), {});
      bool allFilled = true;
      for (std::size_t i = 0; i < holes.size(); ++i) {
        if (!fillHole(holes[i], fills[i])) {
          allFilled = false;
          for (int v : holes[i].cornerVerts) removeAround(v);
        }
      }
      done = allFilled;
    }
    // Growing until nothing is left is no repair: fall back as for a failure.
    if (done && std::count(removed_.begin(), removed_.end(), 0) == 0 &&
        std::count(removedAtStart.begin(), removedAtStart.end(), 0) > 0)
      done = false;
    if (!done) {
      // Leave the holes open, reported: the grid quads away from the bad faces (not the ones the
      // failed rounds cut away), still valid and manifold.
      removed_ = removedAtStart;
      for (int guard = 0; guard < 100 && removeNonManifold(); ++guard) {}
      positions_ = d_.positions;
      sourceFace_ = d_.sourceFace;
      fills.clear();
      holes.clear();
      std::vector<int> pinched;
      findHoles(holes, pinched);
      QuadProblem p;
      p.kind = "repair_failed";
      std::vector<int> faces = regionFaces(allLoopVerts(holes));
      p.count = faces.size();
      p.faces.assign(faces.begin(), faces.begin() + std::min<std::size_t>(20, faces.size()));
      p.message = std::to_string(holes.size()) + " holes around " + std::to_string(faces.size()) +
                  " input faces could not be filled with valid quads (left open)";
      result.unrepaired.push_back(p);
    }
    assemble(result, holes, fills, done);
    validateOutput(result);
    return result;
  }

 private:
  // ---------------------------------------------------------------- setup
  void inputComponents() {
    const int nF = static_cast<int>(mesh_.n_faces());
    faceComponent_.assign(nF, -1);
    int c = 0;
    for (int f = 0; f < nF; ++f) {
      if (faceComponent_[f] >= 0) continue;
      std::vector<int> stack{f};
      faceComponent_[f] = c;
      while (!stack.empty()) {
        int g = stack.back();
        stack.pop_back();
        for (auto h : mesh_.fh_range(Mesh::FaceHandle(g))) {
          auto o = mesh_.opposite_halfedge_handle(h);
          if (mesh_.is_boundary(o)) continue;
          int n = mesh_.face_handle(o).idx();
          if (faceComponent_[n] < 0) faceComponent_[n] = c, stack.push_back(n);
        }
      }
      ++c;
    }
  }

  void seedRemoval() {
    const int nF = static_cast<int>(mesh_.n_faces());
    std::vector<char> bad(nF, 0);
    for (int f : d_.seedFaces) bad[f] = 1;
    // Grown across edges that are not features (twice per ring: about a vertex ring), so a bad
    // region stays on its side of a feature curve where it can.
    for (int ring = 0; ring < 2 * opt_.seed_rings; ++ring) {
      std::vector<char> grown = bad;
      for (int f = 0; f < nF; ++f) {
        if (!bad[f]) continue;
        for (auto h : mesh_.fh_range(Mesh::FaceHandle(f))) {
          auto o = mesh_.opposite_halfedge_handle(h);
          if (mesh_.is_boundary(o) || geo_.feature[mesh_.edge_handle(h).idx()]) continue;
          grown[mesh_.face_handle(o).idx()] = 1;
        }
      }
      bad.swap(grown);
    }

    for (std::size_t q = 0; q < d_.quads.size(); ++q)
      for (int f : d_.footprint[q])
        if (bad[f]) { removed_[q] = 1; break; }
  }

  Vec3 surfaceNormalOf(const std::vector<int>& src, const std::array<int, 4>& quad) const {
    Vec3 n = Vec3::Zero();
    for (int v : quad) n += geo_.normal[src[v]];
    return n;
  }

  static double minJacobian(const std::vector<Vec3>& P, const std::array<int, 4>& q, const Vec3& surface) {
    double m = 1e300;
    for (int k = 0; k < 4; ++k) m = std::min(m, quadCornerScaledJacobian(P, q, k, surface));
    return m;
  }

  // ---------------------------------------------------------------- removal rules
  void removeAround(int v) {
    for (std::size_t q = 0; q < d_.quads.size(); ++q) {
      if (removed_[q]) continue;
      for (int w : d_.quads[q])
        if (w == v) { removed_[q] = 1; break; }
    }
  }

  // Kept quads that are not in the largest kept component of their input component.
  bool removeIslands() {
    const int nQ = static_cast<int>(d_.quads.size());
    std::map<std::pair<int, int>, std::vector<int>> byEdge;
    for (int q = 0; q < nQ; ++q) {
      if (removed_[q]) continue;
      for (int k = 0; k < 4; ++k) {
        int a = d_.quads[q][k], b = d_.quads[q][(k + 1) % 4];
        byEdge[{std::min(a, b), std::max(a, b)}].push_back(q);
      }
    }
    std::vector<int> comp(nQ, -1), size;
    for (int q = 0; q < nQ; ++q) {
      if (removed_[q] || comp[q] >= 0) continue;
      int c = static_cast<int>(size.size());
      size.push_back(0);
      std::vector<int> stack{q};
      comp[q] = c;
      while (!stack.empty()) {
        int r = stack.back();
        stack.pop_back();
        ++size[c];
        for (int k = 0; k < 4; ++k) {
          int a = d_.quads[r][k], b = d_.quads[r][(k + 1) % 4];
          for (int s : byEdge[{std::min(a, b), std::max(a, b)}])
            if (comp[s] < 0) comp[s] = c, stack.push_back(s);
        }
      }
    }
    std::map<int, int> best;  // input component → largest quad component
    for (int q = 0; q < nQ; ++q) {
      if (removed_[q]) continue;
      int ic = faceComponent_[d_.sourceFace[d_.quads[q][0]]];
      auto it = best.find(ic);
      if (it == best.end() || size[comp[q]] > size[it->second]) best[ic] = comp[q];
    }
    bool changed = false;
    for (int q = 0; q < nQ; ++q) {
      if (removed_[q]) continue;
      int ic = faceComponent_[d_.sourceFace[d_.quads[q][0]]];
      if (comp[q] != best[ic]) removed_[q] = 1, changed = true;
    }
    return changed;
  }

  // A directed edge used twice, or a vertex whose kept quads form more than one fan.
  bool removeNonManifold() {
    const int nQ = static_cast<int>(d_.quads.size());
    std::map<std::pair<int, int>, std::vector<int>> directed;
    for (int q = 0; q < nQ; ++q) {
      if (removed_[q]) continue;
      for (int k = 0; k < 4; ++k) directed[{d_.quads[q][k], d_.quads[q][(k + 1) % 4]}].push_back(q);
    }
    bool changed = false;
    for (auto& [e, qs] : directed)
      if (qs.size() > 1)
        for (int q : qs) changed |= !removed_[q], removed_[q] = 1;
    if (changed) return true;
    // Fans: corner (q, k) at v links to the corner of the quad across its outgoing edge v → next.
    std::unordered_map<int, std::vector<std::pair<int, int>>> corners;
    for (int q = 0; q < nQ; ++q)
      if (!removed_[q])
        for (int k = 0; k < 4; ++k) corners[d_.quads[q][k]].push_back({q, k});
    for (auto& [v, cs] : corners) {
      // Union the corners that share an edge at v.
      std::vector<int> parent(cs.size());
      std::iota(parent.begin(), parent.end(), 0);
      std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
      std::map<int, int> byNeighbour;  // other endpoint of an edge at v → first corner using it
      for (std::size_t i = 0; i < cs.size(); ++i) {
        const auto& quad = d_.quads[cs[i].first];
        for (int w : {quad[(cs[i].second + 1) % 4], quad[(cs[i].second + 3) % 4]}) {
          auto it = byNeighbour.find(w);
          if (it == byNeighbour.end()) byNeighbour[w] = static_cast<int>(i);
          else parent[find(static_cast<int>(i))] = find(it->second);
        }
      }
      std::set<int> roots;
      for (std::size_t i = 0; i < cs.size(); ++i) roots.insert(find(static_cast<int>(i)));
      if (roots.size() > 1) {
        for (auto& c : cs) removed_[c.first] = 1;
        changed = true;
      }
    }
    return changed;
  }

  // ---------------------------------------------------------------- holes
  Mesh::HalfedgeHandle nextAlongBoundary(Mesh::HalfedgeHandle h) const {
    return mesh_.opposite_halfedge_handle(mesh_.prev_halfedge_handle(mesh_.opposite_halfedge_handle(h)));
  }
  Vec3 point(Mesh::VertexHandle v) const {
    auto p = mesh_.point(v);
    return Vec3(p[0], p[1], p[2]);
  }

  // Builds the hole loops; false (with the vertices to clear in `pinched`) when a vertex is
  // visited by a hole twice or a hole ends where the boundary walk finds no way back.
  bool findHoles(std::vector<Hole>& holes, std::vector<int>& pinched) {
    const int nQ = static_cast<int>(d_.quads.size());
    std::set<std::pair<int, int>> keptDirected;
    for (int q = 0; q < nQ; ++q)
      if (!removed_[q])
        for (int k = 0; k < 4; ++k) keptDirected.insert({d_.quads[q][k], d_.quads[q][(k + 1) % 4]});
    std::unordered_map<int, std::vector<int>> out;  // hole half-edges b → a, keyed by b
    std::unordered_map<int, int> inDegree;
    std::vector<std::pair<int, int>> holeEdges;
    keptEdgeLength_ = 0;
    int keptEdges = 0;
    for (int q = 0; q < nQ; ++q) {
      if (removed_[q]) continue;
      for (int k = 0; k < 4; ++k) {
        int a = d_.quads[q][k], b = d_.quads[q][(k + 1) % 4];
        keptEdgeLength_ += (d_.positions[a] - d_.positions[b]).norm(), ++keptEdges;
        if (d_.boundaryEdge[q][k] || keptDirected.count({b, a})) continue;
        out[b].push_back(a);
        ++inDegree[a];
        holeEdges.push_back({b, a});
      }
    }
    keptEdgeLength_ = keptEdges ? keptEdgeLength_ / keptEdges : geo_.meanEdgeLength;
    for (auto& [v, o] : out)
      if (o.size() > 1) pinched.push_back(v);
    for (auto& [v, n] : inDegree)
      if (n > 1) pinched.push_back(v);
    if (!pinched.empty()) {
      return false;
    }
    // Chain starts on the input boundary (an outgoing hole edge, no incoming one), by input halfedge.
    std::unordered_map<int, std::vector<int>> startsOn;
    for (auto& [v, o] : out)
      if (!inDegree.count(v)) {
        if (d_.boundaryHalfedge[v] < 0) {
          pinched.push_back(v);
          continue;
        }
        startsOn[d_.boundaryHalfedge[v]].push_back(v);
      }
    if (!pinched.empty()) return false;
    std::set<std::pair<int, int>> visited;
    const std::size_t boundaryHalfedges = std::count(geo_.boundary.begin(), geo_.boundary.end(), true) + 1;
    for (const auto& start : holeEdges) {
      if (visited.count(start)) continue;
      Hole hole;
      std::pair<int, int> e = start;
      bool ok = true;
      for (std::size_t guard = 0; guard < holeEdges.size() + 1; ++guard) {
        visited.insert(e);
        hole.verts.push_back(e.first);
        hole.cornerVerts.push_back(e.first);
        int a = e.second;
        auto it = out.find(a);
        if (it == out.end()) {
          // a ends on the input boundary: walk the boundary forward to the next chain start.
          int s = -1;
          std::vector<std::pair<Vec3, int>> polyline;  // points after a and before s, with the input face
          std::vector<char> corner;
          if (d_.boundaryHalfedge[a] < 0) { pinched.push_back(a); return false; }
          Mesh::HalfedgeHandle h(d_.boundaryHalfedge[a]);
          double from = d_.boundaryParam[a];
          for (std::size_t step = 0; step < boundaryHalfedges && s < 0; ++step) {
            double bestParam = 2;
            auto found = startsOn.find(h.idx());
            if (found != startsOn.end())
              for (int c : found->second) {
                double t = d_.boundaryParam[c];
                if ((step == 0 ? t > from + 1e-12 : t >= 0) && t < bestParam) bestParam = t, s = c;
              }
            if (s >= 0) break;
            auto v = mesh_.to_vertex_handle(h);
            polyline.push_back({point(v), mesh_.face_handle(h).idx()});
            corner.push_back(geo_.corner[v.idx()]);
            h = nextAlongBoundary(h);
          }
          if (s < 0) {
            pinched.push_back(a);
            return false;
          }
          hole.verts.push_back(a);
          hole.cornerVerts.push_back(a);
          BoundaryChain chain;
          chain.pts.push_back(d_.positions[a]);
          chain.faces.push_back(d_.sourceFace[a]);
          chain.corner.push_back(1);
          const double tiny = 1e-9 * (keptEdgeLength_ > 0 ? keptEdgeLength_ : geo_.meanEdgeLength);
          for (std::size_t i = 0; i < polyline.size(); ++i) {
            if ((polyline[i].first - d_.positions[a]).norm() < tiny || (polyline[i].first - d_.positions[s]).norm() < tiny) continue;
            chain.pts.push_back(polyline[i].first);
            chain.faces.push_back(polyline[i].second);
            chain.corner.push_back(corner[i]);
          }
          chain.pts.push_back(d_.positions[s]);
          chain.faces.push_back(mesh_.face_handle(h).idx());
          chain.corner.push_back(1);
          hole.verts.push_back(-1 - static_cast<int>(hole.chains.size()));
          hole.chains.push_back(chain);
          hole.touchesBoundary = true;
          auto so = out.find(s);
          e = {s, so->second.front()};
          if (visited.count(e)) break;
          continue;
        }
        e = {a, it->second.front()};
        if (visited.count(e)) break;
        if (guard == holeEdges.size()) ok = false;
      }
      if (!ok) { pinched.push_back(start.first); return false; }
      // The chain walk appended s's hole edge start as the next iteration's first vertex: the
      // loop closes at `start`.
      materialize(hole);
      holes.push_back(hole);
    }
    return true;
  }

  // Replaces the chain markers of a hole by new vertices on the input boundary: at the boundary's
  // corners and, between them, by arc length at about the kept quads' edge length; one more on the
  // longest piece when the loop would be odd (a quad disk has an even boundary).
  void materialize(Hole& hole) {
    if (hole.chains.empty()) return;
    const double ell = keptEdgeLength_ > 0 ? keptEdgeLength_ : geo_.meanEdgeLength;
    struct Piece { std::size_t chain, from, to; double length; int m; };
    std::vector<Piece> pieces;
    std::size_t count = 0;
    for (int v : hole.verts) count += v >= 0;
    for (std::size_t c = 0; c < hole.chains.size(); ++c) {
      const auto& ch = hole.chains[c];
      std::size_t from = 0;
      for (std::size_t i = 1; i < ch.pts.size(); ++i) {
        if (!ch.corner[i] && i + 1 < ch.pts.size()) continue;
        double L = 0;
        for (std::size_t j = from; j < i; ++j) L += (ch.pts[j + 1] - ch.pts[j]).norm();
        int m = std::max(0, static_cast<int>(std::lround(L / ell)) - 1);
        pieces.push_back({c, from, i, L, m});
        count += m + (i + 1 < ch.pts.size());  // the corner at i is a vertex too
        from = i;
      }
    }
    if (count % 2 && !pieces.empty()) {
      auto longest = std::max_element(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& b) {
        return a.length / (a.m + 1) < b.length / (b.m + 1);
      });
      ++longest->m;
    }
    std::vector<int> verts;
    for (int v : hole.verts) {
      if (v >= 0) { verts.push_back(v); continue; }
      const std::size_t c = static_cast<std::size_t>(-1 - v);
      const auto& ch = hole.chains[c];
      for (const Piece& p : pieces) {
        if (p.chain != c) continue;
        for (int t = 1; t <= p.m; ++t) {
          double target = p.length * t / (p.m + 1), acc = 0;
          for (std::size_t j = p.from; j < p.to; ++j) {
            double l = (ch.pts[j + 1] - ch.pts[j]).norm();
            if (acc + l >= target || j + 1 == p.to) {
              double u = l > 0 ? std::clamp((target - acc) / l, 0.0, 1.0) : 0;
              verts.push_back(addChainVertex((1 - u) * ch.pts[j] + u * ch.pts[j + 1], ch.faces[j + 1]));
              break;
            }
            acc += l;
          }
        }
        if (p.to + 1 < ch.pts.size()) verts.push_back(addChainVertex(ch.pts[p.to], ch.faces[p.to]));
      }
    }
    hole.verts = verts;
  }

  int addChainVertex(const Vec3& p, int face) {
    int id = static_cast<int>(positions_.size());
    positions_.push_back(p);
    sourceFace_.push_back(face);
    return id;
  }

  // Odd closed loops cannot be filled by quads: merge each with another odd or boundary-touching
  // loop by removing the shortest strip of kept quads between them. An odd boundary-touching loop
  // gets one more vertex on its boundary piece instead.
  bool mergeOddHoles(std::vector<Hole>& holes) {
    std::vector<int> odd;
    for (std::size_t i = 0; i < holes.size(); ++i)
      if (holes[i].verts.size() % 2) odd.push_back(static_cast<int>(i));
    if (odd.empty()) return false;
    const int nQ = static_cast<int>(d_.quads.size());
    // Which hole each kept quad touches (through a hole edge), and the quad dual graph.
    std::map<std::pair<int, int>, int> holeOfEdge;  // kept directed edge (a, b) whose reverse is a hole edge
    for (std::size_t i = 0; i < holes.size(); ++i) {
      const auto& vs = holes[i].verts;
      for (std::size_t k = 0; k < vs.size(); ++k) holeOfEdge[{vs[(k + 1) % vs.size()], vs[k]}] = static_cast<int>(i);
    }
    std::map<std::pair<int, int>, int> quadOfDirected;
    std::vector<std::vector<int>> touches(nQ);
    for (int q = 0; q < nQ; ++q) {
      if (removed_[q]) continue;
      for (int k = 0; k < 4; ++k) {
        std::pair<int, int> e{d_.quads[q][k], d_.quads[q][(k + 1) % 4]};
        quadOfDirected[e] = q;
        auto it = holeOfEdge.find(e);
        if (it != holeOfEdge.end()) touches[q].push_back(it->second);
      }
    }
    const int A = odd.front();
    std::vector<int> parent(nQ, -2);
    std::deque<int> queue;
    for (int q = 0; q < nQ; ++q)
      if (!removed_[q] && std::count(touches[q].begin(), touches[q].end(), A)) parent[q] = -1, queue.push_back(q);
    int target = -1;
    while (!queue.empty() && target < 0) {
      int q = queue.front();
      queue.pop_front();
      for (int h : touches[q])
        if (h != A && (holes[h].verts.size() % 2 || holes[h].touchesBoundary)) { target = q; break; }
      if (target >= 0) break;
      for (int k = 0; k < 4; ++k) {
        auto it = quadOfDirected.find({d_.quads[q][(k + 1) % 4], d_.quads[q][k]});
        if (it == quadOfDirected.end() || parent[it->second] != -2) continue;
        parent[it->second] = q;
        queue.push_back(it->second);
      }
    }
    if (target < 0) {
      for (int v : holes[A].cornerVerts) removeAround(v);
      return true;
    }
    for (int q = target; q >= 0; q = parent[q]) removed_[q] = 1;
    return true;
  }

  // ---------------------------------------------------------------- fill
  struct Patch {
    std::vector<Vec2> p2;
    std::vector<Vec3> p3;
    std::vector<char> free;
    std::vector<int> face;  // source face (fixed vertices) or closest face (free ones)
    std::vector<std::array<int, 4>> quads;
    bool planar = false;    // p2 is the loop's projection to the plane (c; t1, t2), normal N
    Vec3 c = Vec3::Zero(), t1 = Vec3::UnitX(), t2 = Vec3::UnitY(), N = Vec3::UnitZ();
  };

  // The input faces near the hole (walking the surface from the loop's faces, within about the
  // hole's size), for projecting interior vertices to the surface.
  std::vector<int> nearFaces(const Hole& hole) const {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300), c = Vec3::Zero();
    for (int v : hole.verts) lo = lo.cwiseMin(positions_[v]), hi = hi.cwiseMax(positions_[v]), c += positions_[v];
    c /= static_cast<double>(hole.verts.size());
    const double R = 0.75 * (hi - lo).norm() + 2 * keptEdgeLength_;
    std::set<int> seen;
    std::vector<int> stack;
    for (int v : hole.verts)
      if (seen.insert(sourceFace_[v]).second) stack.push_back(sourceFace_[v]);
    while (!stack.empty()) {
      int f = stack.back();
      stack.pop_back();
      for (auto h : mesh_.fh_range(Mesh::FaceHandle(f))) {
        auto o = mesh_.opposite_halfedge_handle(h);
        if (mesh_.is_boundary(o)) continue;
        int g = mesh_.face_handle(o).idx();
        if (seen.count(g) || (geo_.centroid[g] - c).norm() > R) continue;
        seen.insert(g);
        stack.push_back(g);
      }
    }
    return std::vector<int>(seen.begin(), seen.end());
  }

  std::pair<Vec3, int> closestAmong(const Vec3& p, const std::vector<int>& faces) const {
    double best = 1e300;
    Vec3 bp = p;
    int bf = faces.empty() ? 0 : faces.front();
    for (int f : faces) {
      auto h = mesh_.halfedge_handle(Mesh::FaceHandle(f));
      Vec3 a = point(mesh_.from_vertex_handle(h)), b = point(mesh_.to_vertex_handle(h)),
           c = point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
      Vec3 x = closestOnTriangle(p, a, b, c);
      double d = (x - p).squaredNorm();
      if (d < best) best = d, bp = x, bf = f;
    }
    return {bp, bf};
  }

  // Closest point of the surface near the hole: a walk from the nearest of the hole's faces to a
  // coarse guess, over vertex-ring neighbourhoods, until the closest face stops changing (the
  // global scan over `faces` is the fallback when the walk does not settle).
  std::pair<Vec3, int> project(const Vec3& p, const std::vector<int>& faces, int start = -1) const {
    if (start < 0) return closestAmong(p, faces);
    int f = start;
    for (int step = 0; step < 12; ++step) {
      std::vector<int> ring;
      for (auto v : mesh_.fv_range(Mesh::FaceHandle(f)))
        for (auto g : mesh_.vf_range(v)) ring.push_back(g.idx());
      auto r = closestAmong(p, ring);
      if (r.second == f) return r;
      f = r.second;
    }
    return closestAmong(p, faces);
  }

  bool fillHole(const Hole& hole, std::vector<std::array<int, 4>>& out) {
    const int n = static_cast<int>(hole.verts.size());
    if (n < 4 || n % 2) return false;
    Patch base;
    Vec3 N = Vec3::Zero(), c = Vec3::Zero();
    for (int v : hole.verts) N += geo_.normal[sourceFace_[v]], c += positions_[v];
    c /= n;
    Vec3 newell = Vec3::Zero();
    for (int k = 0; k < n; ++k) newell += positions_[hole.verts[k]].cross(positions_[hole.verts[(k + 1) % n]]);
    if (N.norm() < 1e-12) N = newell;
    if (N.norm() < 1e-300) return false;
    N.normalize();
    Vec3 t1 = N.unitOrthogonal(), t2 = N.cross(t1);
    for (int v : hole.verts) {
      Vec3 d = positions_[v] - c;
      base.p2.push_back(Vec2(d.dot(t1), d.dot(t2)));
      base.p3.push_back(positions_[v]);
      base.free.push_back(0);
      base.face.push_back(sourceFace_[v]);
    }
    base.planar = simpleCCW(base.p2);
    base.c = c, base.t1 = t1, base.t2 = t2, base.N = N;
    if (!base.planar) {
      // A circle by arc length: convex, so every chord is inside.
      double total = 0;
      std::vector<double> acc{0};
      for (int k = 0; k < n; ++k) total += (base.p3[(k + 1) % n] - base.p3[k]).norm(), acc.push_back(total);
      for (int k = 0; k < n; ++k) base.p2[k] = Vec2(std::cos(2 * kPi * acc[k] / total), std::sin(2 * kPi * acc[k] / total));
    }
    double ell2 = 0;
    for (int k = 0; k < n; ++k) ell2 += (base.p2[(k + 1) % n] - base.p2[k]).norm();
    ell2 /= n;
    std::vector<int> poly(n);
    std::iota(poly.begin(), poly.end(), 0);
    const std::vector<int> faces = nearFaces(hole);

    // Candidate topologies: the greedy one, then randomised among the best chords; ranked by the
    // smallest scaled Jacobian of their uniform-Laplacian embedding in the plane.
    std::mt19937 rng(1234567u + static_cast<unsigned>(n));
    std::vector<Patch> all;
    std::vector<double> planar;
    const int topologies = n > 2 * kAllChordsUpTo ? std::min(4, opt_.fill_candidates) : opt_.fill_candidates;
    for (int t = 0; t < topologies; ++t) {
      Patch p = base;
      bool ok = n == 4 ? (p.quads.push_back({0, 1, 2, 3}), true) : splitGreedy(p, poly, ell2, 0, t == 0 ? nullptr : &rng);
      if (!ok) continue;
      planar.push_back(smoothPlanar(p));
      all.push_back(std::move(p));
      if (n == 4) break;
    }
    std::vector<int> rank(all.size());
    std::iota(rank.begin(), rank.end(), 0);
    std::sort(rank.begin(), rank.end(), [&](int a, int b) { return planar[a] > planar[b]; });
    std::vector<Patch> candidates;
    for (std::size_t i = 0; i < rank.size() && i < 4; ++i) {
      // Three liftings to the surface; the best one is the candidate.
      Patch lifted = all[rank[i]];
      smooth(lifted, faces);
      Patch relaxedLift = lifted;
      auto nb = neighbours(relaxedLift);
      relaxTangentially(relaxedLift, faces, nb);
      Patch relaxed = all[rank[i]];
      relaxTangentially(relaxed, faces, nb);
      double a = patchMinJacobian(lifted), b = patchMinJacobian(relaxedLift), c3 = patchMinJacobian(relaxed);
      if (a >= b && a >= c3) candidates.push_back(std::move(lifted));
      else if (b >= c3) candidates.push_back(std::move(relaxedLift));
      else candidates.push_back(std::move(relaxed));
    }
    std::vector<double> score;
    for (auto& p : candidates) score.push_back(patchMinJacobian(p));
    std::vector<int> order(candidates.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return score[a] > score[b]; });
    int untangled = 0;
    for (int i : order) {
      Patch& p = candidates[i];
      if (score[i] <= kMinFillJacobian) {
        if (untangled++ >= 2) break;  // runtime: only the two best are worth untangling
        untangle(p, faces);
      }
      if (patchMinJacobian(p) <= kMinFillJacobian) continue;
      // Commit: new vertices get ids after the current ones.
      std::vector<int> id(p.p3.size());
      for (int k = 0; k < n; ++k) id[k] = hole.verts[k];
      for (std::size_t k = n; k < p.p3.size(); ++k) {
        id[k] = static_cast<int>(positions_.size());
        positions_.push_back(p.p3[k]);
        sourceFace_.push_back(p.face[k]);
      }
      for (const auto& q : p.quads) out.push_back({id[q[0]], id[q[1]], id[q[2]], id[q[3]]});
      return true;
    }
    return false;
  }

  static bool simpleCCW(const std::vector<Vec2>& p) {
    const int n = static_cast<int>(p.size());
    double area = 0;
    for (int k = 0; k < n; ++k) area += cross2(p[k], p[(k + 1) % n]);
    if (!(area > 0)) return false;
    for (int i = 0; i < n; ++i)
      for (int j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;
        if (segmentsCross(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return false;
      }
    for (int k = 0; k < n; ++k)
      if ((p[k] - p[(k + 1) % n]).norm() < 1e-14) return false;
    return true;
  }

  struct Chord {
    int i = 0, d = 0, k = 0;
    double score = -1e300;
  };

  // Every admissible chord of polygon `poly` (local ids into patch): from poly[i] to poly[i+d]
  // with k interior vertices, d + k odd (both sides even), both sides smaller than the polygon,
  // inside the polygon.
  std::vector<Chord> chords(const Patch& p, const std::vector<int>& poly, double ell) const {
    const int n = static_cast<int>(poly.size());
    std::vector<Chord> out;
    auto P = [&](int idx) { return p.p2[poly[((idx % n) + n) % n]]; };
    // Large polygons: chords only from the flattest corners (they need one most), which keeps a
    // level at O(n²) instead of O(n³).
    std::vector<int> from(n);
    std::iota(from.begin(), from.end(), 0);
    if (n > kAllChordsUpTo) {
      std::vector<double> interior(n);
      for (int i = 0; i < n; ++i) interior[i] = ccwAngle(P(i + 1) - P(i), P(i - 1) - P(i));
      std::partial_sort(from.begin(), from.begin() + kAllChordsUpTo / 4, from.end(),
                        [&](int a, int b) { return interior[a] > interior[b]; });
      from.resize(kAllChordsUpTo / 4);
    }
    for (int i : from)
      for (int d = 3; d <= n - 3; ++d) {
        int j = (i + d) % n;
        Vec2 a = P(i), b = P(j), cvec = b - a;
        double L = cvec.norm();
        if (L < 1e-14) continue;
        // Inside the interior angle at both ends.
        double intI = ccwAngle(P(i + 1) - a, P(i - 1) - a), alphaI = ccwAngle(P(i + 1) - a, cvec);
        double intJ = ccwAngle(P(j + 1) - b, P(j - 1) - b), alphaJ = ccwAngle(P(j + 1) - b, -cvec);
        if (!(alphaI > 1e-9 && alphaI < intI - 1e-9 && alphaJ > 1e-9 && alphaJ < intJ - 1e-9)) continue;
        bool crosses = false;
        for (int e = 0; e < n && !crosses; ++e) {
          int e1 = (e + 1) % n;
          if (e == i || e1 == i || e == j || e1 == j) continue;
          crosses = segmentsCross(a, b, P(e), P(e1));
        }
        if (crosses) continue;
        double ideal = L / ell - 1;
        // Flat or reflex vertices must get an edge into the patch (a quad corner of 180° is
        // degenerate): chords from them score higher.
        auto flat = [](double angle) { return std::clamp((angle - kPi / 2) / (kPi / 2), 0.0, 2.0); };
        // Both sides smaller than the polygon, or one side a quad (cutting a quad off a polygon
        // whose other chords all leave degenerate corners); the depth limit ends any cycle.
        for (int k = (d % 2 == 0 ? 1 : 0); k <= std::max(d - 2, n - d - 2) + 1; k += 2) {
          if (d + 1 + k > n || n - d + 1 + k > n) continue;
          if ((d + 1 + k == n && n - d + 1 + k != 4) || (n - d + 1 + k == n && d + 1 + k != 4)) continue;
          Chord c{i, d, k, 0};
          double q = std::min({splitAngleQuality(alphaI), splitAngleQuality(intI - alphaI), splitAngleQuality(alphaJ),
                               splitAngleQuality(intJ - alphaJ)});
          double spacing = std::abs(std::log((L / (k + 1)) / ell));
          int A = d + 1 + k, B = n - d + 1 + k;
          c.score = q + 0.5 * (flat(intI) + flat(intJ)) - 0.3 * spacing - 0.1 * std::abs(k - ideal) / (ideal + 2) +
                    0.05 * std::min(A, B) / std::max(A, B);
          // A side that is a quad already must not keep a flat fixed corner.
          if (A == 4 && badQuadCorner(p, poly, i, d, true)) continue;
          if (B == 4 && badQuadCorner(p, poly, i, d, false)) continue;
          out.push_back(c);
        }
      }
    return out;
  }

  // Side A (poly[i..i+d]) or B (poly[i+d..i]) of a chord without interior vertices, when it is a
  // quad: does a fixed corner other than the chord's ends have an angle near 0° or 180°?
  static bool badQuadCorner(const Patch& p, const std::vector<int>& poly, int i, int d, bool sideA) {
    const int n = static_cast<int>(poly.size());
    std::vector<int> q;
    if (sideA) for (int t = 0; t <= d; ++t) q.push_back(poly[(i + t) % n]);
    else for (int t = d; t <= n; ++t) q.push_back(poly[(i + t) % n]);
    if (q.size() != 4) return false;
    for (int k = 1; k < 3; ++k) {
      if (p.free[q[k]]) continue;
      Vec2 x = p.p2[q[k]], a = p.p2[q[k + 1]] - x, b = p.p2[q[k - 1]] - x;
      double sine = cross2(a, b) / (a.norm() * b.norm());
      if (!(sine > 0.15)) return true;
    }
    return false;
  }

  bool splitWith(Patch& p, const std::vector<int>& poly, const Chord& c, double ell, int depth, std::mt19937* rng) {
    const int n = static_cast<int>(poly.size());
    int vi = poly[c.i], vj = poly[(c.i + c.d) % n];
    std::vector<int> mid;
    for (int t = 1; t <= c.k; ++t) {
      double u = double(t) / (c.k + 1);
      mid.push_back(static_cast<int>(p.p2.size()));
      p.p2.push_back((1 - u) * p.p2[vi] + u * p.p2[vj]);
      p.p3.push_back((1 - u) * p.p3[vi] + u * p.p3[vj]);
      p.free.push_back(1);
      p.face.push_back(p.face[vi]);
    }
    std::vector<int> A, B;
    for (int t = 0; t <= c.d; ++t) A.push_back(poly[(c.i + t) % n]);
    for (int t = c.k - 1; t >= 0; --t) A.push_back(mid[t]);
    for (int t = c.d; t <= n; ++t) B.push_back(poly[(c.i + t) % n]);
    for (int t = 0; t < c.k; ++t) B.push_back(mid[t]);
    return splitGreedy(p, A, ell, depth + 1, rng) && splitGreedy(p, B, ell, depth + 1, rng);
  }

  // Greedy: the best-scoring chord (with `rng`: one of the three best, at random).
  bool splitGreedy(Patch& p, const std::vector<int>& poly, double ell, int depth, std::mt19937* rng) {
    if (depth > 200) return false;
    if (poly.size() == 4) {
      p.quads.push_back({poly[0], poly[1], poly[2], poly[3]});
      return true;
    }
    std::vector<Chord> cs = chords(p, poly, ell);
    if (cs.empty()) return false;
    std::sort(cs.begin(), cs.end(), [](const Chord& a, const Chord& b) { return a.score > b.score; });
    std::size_t pick = 0;
    if (rng) {
      double u = std::uniform_real_distribution<double>(0, 1)(*rng);
      pick = std::min<std::size_t>(cs.size() - 1, u < 0.6 ? 0 : u < 0.85 ? 1 : 2);
    }
    return splitWith(p, poly, cs[pick], ell, depth, rng);
  }

  // Uniform Laplacian of the free vertices in the plane; the smallest corner sine of the result
  // (the polygon is counter-clockwise, so a valid quad has positive ones).
  static double smoothPlanar(Patch& p) {
    std::vector<std::set<int>> nb(p.p2.size());
    for (const auto& q : p.quads)
      for (int k = 0; k < 4; ++k) nb[q[k]].insert(q[(k + 1) % 4]), nb[q[(k + 1) % 4]].insert(q[k]);
    for (int sweep = 0; sweep < 60; ++sweep)
      for (std::size_t v = 0; v < p.p2.size(); ++v) {
        if (!p.free[v] || nb[v].empty()) continue;
        Vec2 s = Vec2::Zero();
        for (int w : nb[v]) s += p.p2[w];
        p.p2[v] = s / static_cast<double>(nb[v].size());
      }
    double m = 1e300;
    for (const auto& q : p.quads)
      for (int k = 0; k < 4; ++k) {
        Vec2 x = p.p2[q[k]], a = p.p2[q[(k + 1) % 4]] - x, b = p.p2[q[(k + 3) % 4]] - x;
        double an = a.norm(), bn = b.norm();
        m = std::min(m, an > 0 && bn > 0 ? cross2(a, b) / (an * bn) : -1.0);
      }
    return m;
  }

  std::vector<std::vector<int>> neighbours(const Patch& p) const {
    std::vector<std::set<int>> nb(p.p3.size());
    for (const auto& q : p.quads)
      for (int k = 0; k < 4; ++k) nb[q[k]].insert(q[(k + 1) % 4]), nb[q[(k + 1) % 4]].insert(q[k]);
    std::vector<std::vector<int>> out;
    for (auto& s : nb) out.emplace_back(s.begin(), s.end());
    return out;
  }

  // Interior vertices onto the surface. With a planar loop: the planar embedding (smoothPlanar)
  // lifted along the plane's normal to the surface (a hole small against the curvature is a
  // height field over that plane, so the lift keeps the planar quads' orientation), taking the hit
  // nearest to the 3D uniform-Laplacian position; otherwise (and where the line misses) the
  // closest surface point to that position.
  void smooth(Patch& p, const std::vector<int>& faces) const {
    auto nb = neighbours(p);
    for (int sweep = 0; sweep < 60; ++sweep)
      for (std::size_t v = 0; v < p.p3.size(); ++v) {
        if (!p.free[v] || nb[v].empty()) continue;
        Vec3 s = Vec3::Zero();
        for (int w : nb[v]) s += p.p3[w];
        p.p3[v] = s / static_cast<double>(nb[v].size());
      }
    if (!p.planar) {
      relaxTangentially(p, faces, nb);
      return;
    }
    for (std::size_t v = 0; v < p.p3.size(); ++v) {
      if (!p.free[v]) continue;
      if (p.planar) {
        Vec3 o = p.c + p.p2[v].x() * p.t1 + p.p2[v].y() * p.t2;
        double best = 1e300;
        Vec3 hit;
        int hitFace = -1;
        for (int f : faces) {
          auto h = mesh_.halfedge_handle(Mesh::FaceHandle(f));
          Vec3 a = point(mesh_.from_vertex_handle(h)), b = point(mesh_.to_vertex_handle(h)),
               cc = point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
          // Möller–Trumbore, line o + t N (both directions).
          Vec3 e1 = b - a, e2 = cc - a, pv = p.N.cross(e2);
          double det = e1.dot(pv);
          if (std::abs(det) < 1e-300) continue;
          Vec3 tv = o - a;
          double u = tv.dot(pv) / det;
          if (u < -1e-12 || u > 1 + 1e-12) continue;
          Vec3 qv = tv.cross(e1);
          double w = p.N.dot(qv) / det;
          if (w < -1e-12 || u + w > 1 + 1e-12) continue;
          double t = e2.dot(qv) / det;
          Vec3 x = o + t * p.N;
          double dist = (x - p.p3[v]).norm();
          if (dist < best) best = dist, hit = x, hitFace = f;
        }
        if (hitFace >= 0) {
          p.p3[v] = hit, p.face[v] = hitFace;
          continue;
        }
      }
      std::tie(p.p3[v], p.face[v]) = project(p.p3[v], faces);
    }
  }

  // Tangential relaxation on the surface: each free vertex moves towards the centroid of its
  // neighbours within its tangent plane and is put back on the surface by the closest point; the
  // motion is tangential, so vertices do not collapse onto the surface's edges as a projection of
  // the 3D Laplacian does where the surface bends away.
  void relaxTangentially(Patch& p, const std::vector<int>& faces, const std::vector<std::vector<int>>& nb) const {
    for (std::size_t v = 0; v < p.p3.size(); ++v)
      if (p.free[v]) std::tie(p.p3[v], p.face[v]) = project(p.p3[v], faces);
    for (int sweep = 0; sweep < 25; ++sweep)
      for (std::size_t v = 0; v < p.p3.size(); ++v) {
        if (!p.free[v] || nb[v].empty()) continue;
        Vec3 c = Vec3::Zero();
        for (int w : nb[v]) c += p.p3[w];
        c /= static_cast<double>(nb[v].size());
        const Vec3& n = geo_.normal[p.face[v]];
        Vec3 delta = c - p.p3[v];
        delta -= n * n.dot(delta);
        std::tie(p.p3[v], p.face[v]) = project(p.p3[v] + delta, faces, p.face[v]);
      }
  }

  double quadMin(const Patch& p, const std::array<int, 4>& q) const {
    Vec3 n = Vec3::Zero();
    for (int v : q) n += geo_.normal[p.face[v]];
    return minJacobian(p.p3, q, n);
  }

  double patchMinJacobian(const Patch& p) const {
    double m = 1e300;
    for (const auto& q : p.quads) m = std::min(m, quadMin(p, q));
    return p.quads.empty() ? -1 : m;
  }

  // Local search per free vertex in its tangent plane, maximising the smallest scaled Jacobian of
  // its quads (the only ones its position changes).
  void untangle(Patch& p, const std::vector<int>& faces) const {
    std::vector<std::vector<int>> quadsOf(p.p3.size());
    for (std::size_t i = 0; i < p.quads.size(); ++i)
      for (int v : p.quads[i]) quadsOf[v].push_back(static_cast<int>(i));
    const double ell = keptEdgeLength_ > 0 ? keptEdgeLength_ : geo_.meanEdgeLength;
    auto local = [&](int v) {
      double m = 1e300;
      for (int i : quadsOf[v]) m = std::min(m, quadMin(p, p.quads[i]));
      return m;
    };
    for (int sweep = 0; sweep < 30; ++sweep) {
      bool improved = false;
      for (std::size_t v = 0; v < p.p3.size(); ++v) {
        if (!p.free[v]) continue;
        double cur = local(static_cast<int>(v));
        if (cur > 0.5) continue;
        Vec3 n = geo_.normal[p.face[v]];
        Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
        const Vec3 x0 = p.p3[v];
        const int f0 = p.face[v];
        Vec3 bestX = x0;
        int bestF = f0;
        double best = cur;
        for (double step : {0.5, 0.25, 0.1, 0.04}) {
          for (int dir = 0; dir < 8; ++dir) {
            double a = dir * kPi / 4;
            Vec3 x = x0 + step * ell * (std::cos(a) * t1 + std::sin(a) * t2);
            auto [px, pf] = project(x, faces, f0);
            p.p3[v] = px, p.face[v] = pf;
            double s = local(static_cast<int>(v));
            if (s > best + 1e-9) best = s, bestX = px, bestF = pf;
          }
          if (best > cur) break;
        }
        p.p3[v] = bestX, p.face[v] = bestF;
        improved |= best > cur + 1e-9;
      }
      if (!improved || patchMinJacobian(p) > 0.3) break;
    }
  }

  // ---------------------------------------------------------------- report
  std::vector<int> allLoopVerts(const std::vector<Hole>& holes) const {
    std::vector<int> v;
    for (auto& h : holes) v.insert(v.end(), h.cornerVerts.begin(), h.cornerVerts.end());
    return v;
  }

  // The input faces of a repaired region: the footprints of the removed quads connected (through
  // removed quads sharing vertices) to the hole's vertices, and the bad faces among or beside them.
  std::vector<int> regionFaces(const std::vector<int>& loopVerts, std::size_t* removedQuads = nullptr,
                               std::size_t* seedCount = nullptr) const {
    std::set<int> loop(loopVerts.begin(), loopVerts.end());
    std::unordered_map<int, std::vector<int>> removedAt;
    for (std::size_t q = 0; q < d_.quads.size(); ++q)
      if (removed_[q])
        for (int v : d_.quads[q]) removedAt[v].push_back(static_cast<int>(q));
    std::set<int> quads, faces;
    std::vector<int> stack;
    for (int v : loopVerts)
      for (int q : removedAt[v])
        if (quads.insert(q).second) stack.push_back(q);
    while (!stack.empty()) {
      int q = stack.back();
      stack.pop_back();
      for (int v : d_.quads[q])
        for (int r : removedAt[v])
          if (quads.insert(r).second) stack.push_back(r);
    }
    for (int q : quads) faces.insert(d_.footprint[q].begin(), d_.footprint[q].end());
    if (removedQuads) *removedQuads = quads.size();
    for (int v : loopVerts)
      if (v < static_cast<int>(d_.sourceFace.size())) faces.insert(d_.sourceFace[v]);
    // The bad faces that caused the region: those at or next to (one vertex ring) its faces; they
    // come first in the list.
    std::set<int> seeds;
    for (int f : d_.seedFaces) {
      if (seeds.count(f)) continue;
      bool near = faces.count(f) > 0;
      for (auto v : mesh_.fv_range(Mesh::FaceHandle(f)))
        for (auto g : mesh_.vf_range(v)) near |= faces.count(g.idx()) > 0;
      if (near) seeds.insert(f);
    }
    std::vector<int> list(seeds.begin(), seeds.end());
    for (int f : faces)
      if (!seeds.count(f)) list.push_back(f);
    if (seedCount) *seedCount = seeds.size();
    return list;
  }

  void assemble(RepairQuadHolesResult& r, const std::vector<Hole>& holes,
                const std::vector<std::vector<std::array<int, 4>>>& fills, bool done) {
    std::vector<std::array<int, 4>> quads;
    for (std::size_t q = 0; q < d_.quads.size(); ++q)
      if (!removed_[q]) quads.push_back(d_.quads[q]);
    std::vector<char> seedFace(mesh_.n_faces(), 0);
    for (std::size_t i = 0; i < d_.seedFaces.size(); ++i) seedFace[d_.seedFaces[i]] = 1;
    for (std::size_t i = 0; i < fills.size() && done; ++i) {
      quads.insert(quads.end(), fills[i].begin(), fills[i].end());
      std::size_t removedHere = 0, seedCount = 0;
      std::vector<int> faces = regionFaces(holes[i].cornerVerts, &removedHere, &seedCount);
      std::map<std::string, int> why;
      std::set<int> seedsHere(faces.begin(), faces.begin() + seedCount);
      for (std::size_t s = 0; s < d_.seedFaces.size(); ++s)
        if (seedsHere.count(d_.seedFaces[s])) ++why[d_.seedKinds[d_.seedReason[s]]];
      std::string reasons;
      for (auto& [k, c] : why) reasons += (reasons.empty() ? "" : ", ") + k + " ×" + std::to_string(c);
      if (reasons.empty()) reasons = invertedKept_.empty() ? "non-manifold or parity fix" : "inverted or non-manifold grid quads";
      QuadProblem p;
      p.kind = "repaired_region";
      p.count = faces.size();
      p.faces.assign(faces.begin(), faces.begin() + std::min<std::size_t>(20, faces.size()));
      p.quadsFilled = fills[i].size();
      p.quadsRemoved = removedHere;
      p.message = std::to_string(faces.size()) + " input faces (" + reasons + "): hole of " +
                  std::to_string(holes[i].verts.size()) + " edges" + (holes[i].touchesBoundary ? " (on the boundary)" : "") +
                  " filled with " + std::to_string(fills[i].size()) + " quads, not the field-aligned grid";
      r.repairs.push_back(p);
    }
    // Compact the vertices.
    std::vector<int> id(positions_.size(), -1);
    for (auto& q : quads)
      for (int& v : q) {
        if (id[v] < 0) {
          id[v] = static_cast<int>(r.positions.size());
          r.positions.push_back(positions_[v]);
          r.sourceFace.push_back(sourceFace_[v]);
        }
        v = id[v];
      }
    r.quads = std::move(quads);
  }

  // What the repair could not give back: input components without quads, a closed input with an
  // open output (holes left), fewer boundary loops than the input.
  void validateOutput(RepairQuadHolesResult& r) const {
    std::set<int> covered;
    for (int f : r.sourceFace) covered.insert(faceComponent_[f]);
    std::vector<int> lost;
    for (int f = 0; f < static_cast<int>(mesh_.n_faces()); ++f)
      if (!covered.count(faceComponent_[f])) lost.push_back(f);
    if (!lost.empty()) {
      QuadProblem p;
      p.kind = "repair_failed";
      std::vector<int> seeds(d_.seedFaces);
      std::sort(seeds.begin(), seeds.end());
      seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
      const std::vector<int>& where = seeds.empty() ? lost : seeds;
      p.count = lost.size();
      p.faces.assign(where.begin(), where.begin() + std::min<std::size_t>(20, where.size()));
      p.message = std::to_string(lost.size()) + " input faces have no valid grid quads near them (the map is bad on " +
                  std::to_string(seeds.size()) + " faces): no quads there";
      r.unrepaired.push_back(p);
    }
    std::map<std::pair<int, int>, int> directed;
    for (const auto& q : r.quads)
      for (int k = 0; k < 4; ++k) ++directed[{q[k], q[(k + 1) % 4]}];
    std::size_t open = 0;
    std::vector<int> where;
    for (const auto& [e, n] : directed)
      if (!directed.count({e.second, e.first})) ++open, where.push_back(r.sourceFace[e.first]);
    const bool inputClosed = std::none_of(geo_.boundary.begin(), geo_.boundary.end(), [](bool b) { return b; });
    if (inputClosed && open > 0 && r.unrepaired.empty()) {
      QuadProblem p;
      p.kind = "not_closed";
      p.count = open;
      p.faces.assign(where.begin(), where.begin() + std::min<std::size_t>(20, where.size()));
      p.message = std::to_string(open) + " quad edges on a hole of the output (the input is closed)";
      r.unrepaired.push_back(p);
    }
  }

  const Mesh& mesh_;
  const Geometry& geo_;
  const QuadDraft& d_;
  const RepairQuadHolesOptions& opt_;
  std::vector<char> removed_;
  std::vector<int> invertedKept_;
  std::vector<int> faceComponent_;
  std::vector<Vec3> positions_;
  std::vector<int> sourceFace_;
  double keptEdgeLength_ = 0;
};

}  // namespace

double quadCornerScaledJacobian(const std::vector<Vec3>& P, const std::array<int, 4>& f, int k, const Vec3& surface) {
  Vec3 n = (P[f[2]] - P[f[0]]).cross(P[f[3]] - P[f[1]]);
  if (n.norm() > 0) n.normalize();
  else n = surface.norm() > 0 ? Vec3(surface.normalized()) : Vec3(0, 0, 1);
  if (n.dot(surface) < 0) n = -n;
  Vec3 p = P[f[k]], a = P[f[(k + 1) % 4]] - p, b = P[f[(k + 3) % 4]] - p;
  double an = a.norm(), bn = b.norm();
  if (an <= 0 || bn <= 0) return -1;
  return a.cross(b).dot(n) / (an * bn);
}

RepairQuadHolesResult repairQuadHoles(const Mesh& mesh, const Geometry& geometry, const QuadDraft& draft,
                                      const RepairQuadHolesOptions& options) {
  RepairQuadHolesResult r;
  const std::size_t nV = draft.positions.size(), nQ = draft.quads.size();
  if (draft.sourceFace.size() != nV || draft.boundaryHalfedge.size() != nV || draft.boundaryParam.size() != nV ||
      draft.boundaryEdge.size() != nQ || draft.footprint.size() != nQ || draft.seedReason.size() != draft.seedFaces.size()) {
    r.status = Status::internal("repairQuadHoles: draft arrays of inconsistent sizes");
    return r;
  }
  try {
    Repairer repairer(mesh, geometry, draft, options);
    r = repairer.run();
  } catch (const std::exception& e) {
    r.status = Status::internal(std::string("repairQuadHoles: ") + e.what());
  }
  return r;
}

}  // namespace mf
