#include "core/quads/extract_quads.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "core/common/timer.h"
#include "core/mesh/mesh_topology.h"
#include "core/quads/repair_quad_holes.h"
#include "core/quads/surface_topology.h"

namespace mf {

namespace {

// A uv coordinate within kIntegerTol of an integer is that integer. parameterize() counts an integer
// condition as met at the same distance (its kIntegral): a constrained coordinate (a vertex on a
// boundary or feature iso-line, a singular vertex) is a sum of a few rounded integers with small
// integer coefficients, exact up to a few ulps of |uv| (≲ 1e-11 for |uv| ≲ 1e4), whereas a free
// coordinate lands that close to an integer only by chance (probability ~2e-6 per coordinate; the
// snap then moves a quad vertex by a millionth of a cell). Snapping makes the degenerate
// configurations of an integer-grid map — edges along iso-lines, vertices on grid points — exact,
// so the predicates below decide them the same way whatever the solve's last bits were. Without it
// they mixed units: a point within kOnTol (a uv distance) of an edge lies on it and that edge is no
// exit, yet the next edge must be hit within a ray parameter of 1e-9 and the next face's corner
// sector must hold the direction within an angle of 1e-9. A trace along a chain of edges on an
// iso-line (a boundary or feature) whose vertices were 1e-9 cells off it then missed the chain's
// next vertex by more than the parameter tolerance (no exit: "trace_no_grid_point"), or reached the
// vertex and found its direction 1e-9 / edge length radians outside every sector
// ("trace_vertex_turn"); a map moved by 1e-9 of a cell lost 235 of fandisk's 5,206 grid quads and
// 120 of flat_plate_holes' 745 that way (extraction_stability_test).
constexpr double kIntegerTol = 1e-6;
constexpr double kOnTol = 1e-6;      // uv distance under which a point lies on an edge / vertex / integer
constexpr double kStepTol = 1e-9;    // ray parameters below this are the start point itself
const Vec2 kDirections[4] = {Vec2(1, 0), Vec2(0, 1), Vec2(-1, 0), Vec2(0, -1)};

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

enum class Where { Face, Edge, Vertex };

// How a traced grid line ended; every failure is a problem kind of its own.
enum class TraceEnd { Ok, Boundary, NotInteger, NoGridPoint, Fold, Vertex, TooLong };
constexpr int kTraceFailures = 7;
const char* const kTraceKind[kTraceFailures] = {"", "trace_left_surface", "trace_non_integer_end", "trace_no_grid_point",
                                               "trace_into_fold", "trace_vertex_turn", "trace_too_long"};
const char* const kTraceWhy[kTraceFailures] = {
    "", "grid lines that leave the surface through its boundary",
    "grid lines whose unit step does not end at an integer point (the map is not an integer-grid map there)",
    "grid lines that end at an integer point no face holds", "grid lines that run into a folded face",
    "grid lines through a mesh vertex that continue in no face", "grid lines that cross too many faces"};

struct Sector {          // the part of a face around a grid point, in that face's chart
  int face;
  Vec2 at;               // the grid point in this face's uv
  Vec2 start, end;       // CCW from start to end (zero vectors: full circle)
  bool includeEnd;       // the end direction is owned too (boundary sectors)
};

struct HalfEdge {
  int from = -1, to = -1;
  int face = -1;         // face the trace starts in
  Vec2 dir = Vec2::Zero();      // start direction in that face's chart
  double angle = 0;      // ordering key around `from`
  int endFace = -1;      // face the trace ends in
  Vec2 arrival = Vec2::Zero();  // direction at the end, in endFace's chart
  int twin = -1, next = -1;
  bool outside = false;  // runs along the input boundary with the outside of the surface on its left
  int failFace = -1;     // where the trace failed
  std::vector<int> faces;  // input faces the trace crosses
};

struct GridPoint {
  Where where;
  int element;
  Vec3 position;
  int sourceFace;
  bool boundary = false;
  int boundaryHalfedge = -1;  // face-side input boundary halfedge the point lies on
  double boundaryParam = 0;   // along it, in [0, 1)
  Vec2 key;              // integer uv: in the face's chart (Face), in f0's chart (Edge); unused for Vertex
  std::vector<int> out;  // outgoing half-edges, counter-clockwise
};

// The map with every vertex's coordinates within kIntegerTol of an integer set to it, the same in
// every chart: around each vertex one copy is snapped and carried to the other faces through the
// transitions of the edges between them (quarter turns and integer translations: exact), so the
// copies agree to the last bit. A copy farther than kIntegerTol from the carried value (a map that
// is not seamless there) keeps its own value, snapped by the same rule.
SeamlessMap snapToIntegers(const Mesh& mesh, const SeamlessMap& map) {
  SeamlessMap out = map;
  auto snap = [](Vec2 p) {
    for (int k = 0; k < 2; ++k)
      if (std::abs(p[k] - std::round(p[k])) <= kIntegerTol) p[k] = std::round(p[k]);
    return p;
  };
  auto cornerOf = [&](int f, int v) {
    auto c = faceCorners(mesh, Mesh::FaceHandle(f));
    for (int k = 0; k < 3; ++k)
      if (c[k] == v) return k;
    return -1;
  };
  auto carry = [&](Mesh::EdgeHandle e, int from, const Vec2& p) {
    return pointAcrossEdge(map, e.idx(), from == mesh.face_handle(mesh.halfedge_handle(e, 0)).idx(), p);
  };
  std::vector<int> stack;
  std::vector<std::pair<int, Vec2>> reached;  // face → the vertex's uv there
  for (auto v : mesh.vertices()) {
    reached.clear();
    for (auto f : mesh.vf_range(v)) {
      reached.push_back({f.idx(), snap(map.uv[f.idx()][cornerOf(f.idx(), v.idx())])});
      break;
    }
    if (reached.empty()) continue;
    stack.assign(1, 0);
    while (!stack.empty()) {
      const auto [f, p] = reached[stack.back()];
      stack.pop_back();
      for (auto h : mesh.fh_range(Mesh::FaceHandle(f))) {
        if (mesh.from_vertex_handle(h) != v && mesh.to_vertex_handle(h) != v) continue;
        auto opp = mesh.opposite_halfedge_handle(h);
        if (mesh.is_boundary(opp)) continue;
        const int g = mesh.face_handle(opp).idx();
        if (std::any_of(reached.begin(), reached.end(), [&](const auto& x) { return x.first == g; })) continue;
        const Vec2 own = map.uv[g][cornerOf(g, v.idx())];
        Vec2 q = carry(mesh.edge_handle(h), f, p);
        if ((q - own).norm() > kIntegerTol) q = snap(own);
        reached.push_back({g, q});
        stack.push_back(static_cast<int>(reached.size()) - 1);
      }
    }
    for (const auto& [f, p] : reached) out.uv[f][cornerOf(f, v.idx())] = p;
  }
  return out;
}

class Extractor {
 public:
  Extractor(const Mesh& mesh, const SeamlessMap& map)
      : mesh_(mesh), map_(map) {
    const int nF = static_cast<int>(mesh.n_faces());
    he_.resize(nF);
    vtx_.resize(nF);
    for (int f = 0; f < nF; ++f) {
      auto h = mesh.halfedge_handle(Mesh::FaceHandle(f));
      for (int c = 0; c < 3; ++c) {
        he_[f][c] = h;
        vtx_[f][c] = mesh.from_vertex_handle(h).idx();
        h = mesh.next_halfedge_handle(h);
      }
    }
  }

  QuadExtractionResult run(QuadDraft* draft) {
    QuadExtractionResult result;
    const int nF = static_cast<int>(mesh_.n_faces());
    std::vector<char> flipped(nF, 0);
    for (int f : map_.flippedFaces) flipped[f] = 1;
    for (int f = 0; f < nF; ++f) {
      const auto& u = map_.uv[f];
      if (!(cross(u[1] - u[0], u[2] - u[0]) > 0)) flipped[f] = 1;
    }
    std::vector<int> flippedList;
    for (int f = 0; f < nF; ++f)
      if (flipped[f]) flippedList.push_back(f);
    if (!flippedList.empty()) addProblem(result, "fold_over", "faces whose parameterization is folded or degenerate", flippedList);
    addSeeds(draft, "fold_over", flippedList);
    flipped_ = flipped;

    for (int f = 0; f < nF; ++f)
      if (!flipped[f]) collectGridPoints(f);
    result.gridPoints = points_.size();
    for (int p = 0; p < static_cast<int>(points_.size()); ++p) buildOutgoing(p);

    std::vector<int> unmatched;
    std::vector<std::vector<int>> failed(kTraceFailures);
    for (auto& h : halfedges_) {
      TraceEnd end = trace(h);
      if (end != TraceEnd::Ok) {
        failed[static_cast<int>(end)].push_back(h.face);
        // The face where the trace failed (its start face only holds the missing edge's quads,
        // which are never formed).
        addSeeds(draft, kTraceKind[static_cast<int>(end)], {h.failFace >= 0 ? h.failFace : h.face});
      }
    }
    for (int k = 1; k < kTraceFailures; ++k)
      if (!failed[k].empty()) addProblem(result, kTraceKind[k], kTraceWhy[k], failed[k]);
    pairTwins(unmatched, draft);
    if (!unmatched.empty()) addProblem(result, "unpaired_edge", "grid edges without a partner in the opposite direction", unmatched);
    linkFaces(result, draft);
    return result;
  }

 private:
  void addProblem(QuadExtractionResult& r, const std::string& kind, const std::string& what, const std::vector<int>& faces) {
    QuadProblem p;
    p.kind = kind;
    p.count = faces.size();
    p.faces.assign(faces.begin(), faces.begin() + std::min<std::size_t>(20, faces.size()));
    p.message = std::to_string(faces.size()) + " " + what;
    r.problems.push_back(p);
  }

  void addSeeds(QuadDraft* draft, const std::string& kind, const std::vector<int>& faces) {
    if (!draft || faces.empty()) return;
    auto it = std::find(draft->seedKinds.begin(), draft->seedKinds.end(), kind);
    int k = static_cast<int>(it - draft->seedKinds.begin());
    if (it == draft->seedKinds.end()) draft->seedKinds.push_back(kind);
    for (int f : faces) draft->seedFaces.push_back(f), draft->seedReason.push_back(k);
  }

  int f0(int e) const { return mesh_.face_handle(mesh_.halfedge_handle(Mesh::EdgeHandle(e), 0)).idx(); }

  // Chart change across edge e, leaving face `from`.
  Vec2 mapPoint(int e, int from, const Vec2& p) const { return pointAcrossEdge(map_, e, from == f0(e), p); }
  Vec2 mapDir(int e, int from, const Vec2& d) const { return directionAcrossEdge(map_, e, from == f0(e), d); }
  int cornerOfVertex(int f, int v) const {
    for (int c = 0; c < 3; ++c)
      if (vtx_[f][c] == v) return c;
    return -1;
  }
  Vec3 pos(int v) const {
    auto p = mesh_.point(Mesh::VertexHandle(v));
    return Vec3(p[0], p[1], p[2]);
  }

  // Classify integer point q of face f: on a vertex, an edge or inside; -1 when outside.
  int locate(int f, const Vec2& q, bool create) {
    const auto& u = map_.uv[f];
    for (int c = 0; c < 3; ++c)
      if ((q - u[c]).norm() <= kOnTol) return point(Where::Vertex, vtx_[f][c], 0, 0, f, c, 0, q, create);
    double dist[3];
    for (int k = 0; k < 3; ++k) {
      Vec2 e = u[(k + 1) % 3] - u[k];
      dist[k] = cross(e, q - u[k]) / e.norm();
      if (dist[k] < -kOnTol) return -1;
    }
    for (int k = 0; k < 3; ++k)
      if (std::abs(dist[k]) <= kOnTol) {
        int e = mesh_.edge_handle(he_[f][k]).idx();
        Vec2 key = f == f0(e) ? q : mapPoint(e, f, q);
        Vec2 a = u[k], b = u[(k + 1) % 3];
        double s = (q - a).dot(b - a) / (b - a).squaredNorm();
        return point(Where::Edge, e, std::lround(key.x()), std::lround(key.y()), f, k, s, q, create);
      }
    return point(Where::Face, f, std::lround(q.x()), std::lround(q.y()), f, 0, 0, q, create);
  }

  int point(Where w, int element, long i, long j, int f, int local, double s, const Vec2& q, bool create) {
    auto key = std::make_tuple(static_cast<int>(w), element, i, j);
    auto it = index_.find(key);
    if (it != index_.end()) return it->second;
    if (!create) return -1;
    GridPoint g;
    g.where = w;
    g.element = element;
    g.sourceFace = f;
    g.key = Vec2(double(i), double(j));
    if (w == Where::Vertex) {
      g.position = pos(element);
      g.boundary = mesh_.is_boundary(Mesh::VertexHandle(element));
      if (g.boundary)
        for (auto oh : mesh_.voh_range(Mesh::VertexHandle(element)))
          if (!mesh_.is_boundary(oh) && mesh_.is_boundary(mesh_.opposite_halfedge_handle(oh))) g.boundaryHalfedge = oh.idx();
    } else if (w == Where::Edge) {
      g.position = (1 - s) * pos(vtx_[f][local]) + s * pos(vtx_[f][(local + 1) % 3]);
      g.boundary = mesh_.is_boundary(Mesh::EdgeHandle(element));
      if (g.boundary) g.boundaryHalfedge = he_[f][local].idx(), g.boundaryParam = std::clamp(s, 0.0, 1.0 - 1e-12);
    } else {
      const auto& u = map_.uv[f];
      double A = cross(u[1] - u[0], u[2] - u[0]);
      double l1 = cross(q - u[0], u[2] - u[0]) / A, l2 = cross(u[1] - u[0], q - u[0]) / A;
      g.position = (1 - l1 - l2) * pos(vtx_[f][0]) + l1 * pos(vtx_[f][1]) + l2 * pos(vtx_[f][2]);
    }
    int id = static_cast<int>(points_.size());
    points_.push_back(g);
    index_[key] = id;
    return id;
  }

  void collectGridPoints(int f) {
    const auto& u = map_.uv[f];
    double lo[2], hi[2];
    for (int k = 0; k < 2; ++k) {
      lo[k] = std::min({u[0][k], u[1][k], u[2][k]});
      hi[k] = std::max({u[0][k], u[1][k], u[2][k]});
    }
    for (long i = std::lround(std::ceil(lo[0] - kOnTol)); i <= std::lround(std::floor(hi[0] + kOnTol)); ++i)
      for (long j = std::lround(std::ceil(lo[1] - kOnTol)); j <= std::lround(std::floor(hi[1] + kOnTol)); ++j)
        locate(f, Vec2(double(i), double(j)), true);
  }

  // The faces around a vertex in counter-clockwise order (starting after the boundary, if any).
  std::vector<Mesh::HalfedgeHandle> fan(int v) const {
    Mesh::VertexHandle vh(v);
    Mesh::HalfedgeHandle start;
    for (auto oh : mesh_.voh_range(vh))
      if (!mesh_.is_boundary(oh) && mesh_.is_boundary(mesh_.opposite_halfedge_handle(oh))) start = oh;
    if (!start.is_valid())
      for (auto oh : mesh_.voh_range(vh))
        if (!mesh_.is_boundary(oh)) { start = oh; break; }
    std::vector<Mesh::HalfedgeHandle> out;
    if (!start.is_valid()) return out;
    auto h = start;
    do {
      out.push_back(h);
      h = mesh_.opposite_halfedge_handle(mesh_.prev_halfedge_handle(h));
    } while (!mesh_.is_boundary(h) && h != start && out.size() < 1000);
    return out;
  }

  std::vector<Sector> sectors(int p) {
    const GridPoint& g = points_[p];
    std::vector<Sector> s;
    if (g.where == Where::Face) {
      s.push_back({g.element, g.key, Vec2::Zero(), Vec2::Zero(), false});
    } else if (g.where == Where::Edge) {
      Mesh::EdgeHandle eh(g.element);
      const Vec2 atF0 = g.key;
      bool boundary = mesh_.is_boundary(eh);
      for (int side = 0; side < 2; ++side) {
        auto h = mesh_.halfedge_handle(eh, side);
        if (mesh_.is_boundary(h)) continue;
        int f = mesh_.face_handle(h).idx();
        if (flipped_[f]) continue;
        int k = 0;
        while (he_[f][k] != h) ++k;
        Vec2 at = (f == f0(g.element)) ? atF0 : mapPoint(g.element, f0(g.element), atF0);
        const auto& u = map_.uv[f];
        Vec2 along = u[(k + 1) % 3] - u[k];  // exactly a half plane, whatever the rounding of `at`
        s.push_back({f, at, along, -along, boundary});
      }
    } else {
      auto hs = fan(g.element);
      bool boundary = mesh_.is_boundary(Mesh::VertexHandle(g.element));
      for (std::size_t i = 0; i < hs.size(); ++i) {
        int f = mesh_.face_handle(hs[i]).idx();
        if (flipped_[f]) continue;
        int c = cornerOfVertex(f, g.element);
        const auto& u = map_.uv[f];
        s.push_back({f, u[c], u[(c + 1) % 3] - u[c], u[(c + 2) % 3] - u[c], boundary && i + 1 == hs.size()});
      }
    }
    return s;
  }

  // Is direction d in the half-open sector [start, end) (closed when includeEnd), sweeping CCW?
  // Sectors are at most a half plane (a face corner, or one side of an edge).
  static bool inSector(const Sector& s, const Vec2& d, double* angle) {
    auto ccwAngle = [](const Vec2& from, const Vec2& to) {
      double a = std::atan2(cross(from, to), from.dot(to));
      return a < 0 ? a + 2 * kPi : a;
    };
    constexpr double tol = 1e-9;
    double a = s.start.isZero() ? ccwAngle(Vec2(1, 0), d) : ccwAngle(s.start, d);
    if (a > 2 * kPi - tol) a = 0;
    if (s.start.isZero()) {
      *angle = a;
      return true;
    }
    double span = ccwAngle(s.start, s.end);
    if (a < span - tol || (s.includeEnd && a <= span + tol)) {
      *angle = a < tol ? 0.0 : a;
      return true;
    }
    return false;
  }

  void buildOutgoing(int p) {
    auto ss = sectors(p);
    for (std::size_t i = 0; i < ss.size(); ++i)
      for (const Vec2& d : kDirections) {
        double angle;
        if (!inSector(ss[i], d, &angle)) continue;
        HalfEdge h;
        h.from = p;
        h.face = ss[i].face;
        h.dir = d;
        h.angle = 10.0 * i + angle;  // sectors in CCW order, then the angle within the sector
        starts_.push_back(ss[i].at);
        points_[p].out.push_back(static_cast<int>(halfedges_.size()));
        halfedges_.push_back(h);
      }
    auto& out = points_[p].out;
    std::sort(out.begin(), out.end(), [&](int a, int b) { return std::tie(halfedges_[a].angle, a) < std::tie(halfedges_[b].angle, b); });
  }

  // Find the face around vertex v (reached in face f's chart) whose corner sector holds direction d;
  // updates f, d and returns the vertex's uv in the new face.
  bool turnAroundVertex(int v, int& f, Vec2& d, Vec2& at) {
    auto hs = fan(v);
    int n = static_cast<int>(hs.size());
    int i0 = -1;
    for (int i = 0; i < n; ++i)
      if (mesh_.face_handle(hs[i]).idx() == f) i0 = i;
    if (i0 < 0) return false;
    bool boundary = mesh_.is_boundary(Mesh::VertexHandle(v));
    // Walk counter-clockwise, then (from the start again) clockwise.
    for (int dirn = 0; dirn < 2; ++dirn) {
      int face = f;
      Vec2 dd = d;
      for (int step = 0; step < n; ++step) {
        int i = dirn == 0 ? (i0 + step) % n : (i0 - step + n) % n;
        if (step > 0) {
          int prev = dirn == 0 ? (i - 1 + n) % n : (i + 1) % n;
          if (boundary && ((dirn == 0 && i < prev) || (dirn == 1 && i > prev))) break;  // passed the boundary
          auto crossed = dirn == 0 ? mesh_.prev_halfedge_handle(hs[prev]) : hs[prev];
          int e = mesh_.edge_handle(crossed).idx();
          dd = mapDir(e, face, dd);
          face = mesh_.face_handle(hs[i]).idx();
        }
        if (flipped_[face]) break;
        int c = cornerOfVertex(face, v);
        const auto& u = map_.uv[face];
        Sector s{face, u[c], u[(c + 1) % 3] - u[c], u[(c + 2) % 3] - u[c], boundary && i == n - 1};
        double angle;
        if (inSector(s, dd, &angle)) {
          f = face;
          d = dd;
          at = u[c];
          return true;
        }
      }
    }
    return false;
  }

  TraceEnd trace(HalfEdge& h) {
    int f = h.face;
    Vec2 p = starts_[&h - halfedges_.data()];
    Vec2 d = h.dir;
    double remaining = 1.0;
    TraceEnd end = traceFrom(h, f, p, d, remaining);
    if (end != TraceEnd::Ok) h.failFace = f;
    return end;
  }

  void noteFace(HalfEdge& h, int f, const Vec2& m) {
    const auto& u = map_.uv[f];
    for (int k = 0; k < 3; ++k) {
      Vec2 e = u[(k + 1) % 3] - u[k];
      if (std::abs(cross(e, m - u[k])) / e.norm() <= kOnTol) return;
    }
    if (h.faces.empty() || h.faces.back() != f) h.faces.push_back(f);
  }

  TraceEnd traceFrom(HalfEdge& h, int& f, Vec2 p, Vec2 d, double remaining) {
    for (int step = 0; step < 100000; ++step) {
      const auto& u = map_.uv[f];
      double best = 1e300;
      int bestK = -1;
      for (int k = 0; k < 3; ++k) {
        Vec2 a = u[k], b = u[(k + 1) % 3], e = b - a;
        // Edges the current point lies on (it starts there, or entered through them) are not exits.
        if (std::abs(cross(e, p - a)) / e.norm() <= kOnTol) continue;
        double den = cross(d, e);
        if (std::abs(den) < 1e-14 * e.norm()) continue;
        double s = cross(a - p, e) / den, t = cross(a - p, d) / den;
        if (s > kStepTol && t >= -1e-9 && t <= 1 + 1e-9 && s < best) best = s, bestK = k;
      }
      // The faces the line runs through the inside of (a piece along an edge, e.g. a feature
      // edge, belongs to neither side).
      noteFace(h, f, p + 0.5 * std::min(best, remaining) * d);
      if (bestK < 0 || best >= remaining - kStepTol) {
        Vec2 q = p + remaining * d;
        Vec2 qi(std::round(q.x()), std::round(q.y()));
        if ((q - qi).norm() > 1e-4) return TraceEnd::NotInteger;
        int id = locate(f, qi, false);
        if (id < 0) return TraceEnd::NoGridPoint;
        h.to = id;
        h.endFace = f;
        h.arrival = d;
        return TraceEnd::Ok;
      }
      Vec2 x = p + best * d;
      remaining -= best;
      const Vec2& a = u[bestK];
      const Vec2& b = u[(bestK + 1) % 3];
      int vAt = -1;
      if ((x - a).norm() <= kOnTol) vAt = bestK;
      else if ((x - b).norm() <= kOnTol) vAt = (bestK + 1) % 3;
      if (vAt >= 0) {
        Vec2 at;
        if (!turnAroundVertex(vtx_[f][vAt], f, d, at)) return TraceEnd::Vertex;
        p = at;  // the edges through the vertex contain p and are skipped
        continue;
      }
      auto hk = he_[f][bestK];
      auto opp = mesh_.opposite_halfedge_handle(hk);
      if (mesh_.is_boundary(opp)) return TraceEnd::Boundary;
      int e = mesh_.edge_handle(hk).idx();
      int g = mesh_.face_handle(opp).idx();
      if (flipped_[g]) { f = g; return TraceEnd::Fold; }
      p = mapPoint(e, f, x);
      d = mapDir(e, f, d);
      f = g;
    }
    return TraceEnd::TooLong;
  }

  void pairTwins(std::vector<int>& unmatched, QuadDraft* draft) {
    for (std::size_t i = 0; i < halfedges_.size(); ++i) {
      HalfEdge& h = halfedges_[i];
      if (h.to < 0 || h.twin >= 0) continue;
      int chosen = -1;
      for (int j : points_[h.to].out) {
        const HalfEdge& c = halfedges_[j];
        if (c.to != h.from || c.twin >= 0 || j == static_cast<int>(i)) continue;
        if (chosen < 0) chosen = j;
        if (c.face == h.endFace && (c.dir + h.arrival).norm() < 1e-9) { chosen = j; break; }
      }
      if (chosen < 0) {
        unmatched.push_back(h.face);
        addSeeds(draft, "unpaired_edge", h.faces);
        continue;
      }
      h.twin = chosen;
      halfedges_[chosen].twin = static_cast<int>(i);
    }
  }

  void linkFaces(QuadExtractionResult& result, QuadDraft* draft) {
    for (std::size_t i = 0; i < halfedges_.size(); ++i) {
      HalfEdge& h = halfedges_[i];
      if (h.twin < 0) continue;
      const auto& out = points_[h.to].out;
      int m = static_cast<int>(out.size());
      int at = static_cast<int>(std::find(out.begin(), out.end(), h.twin) - out.begin());
      if (at == 0 && points_[h.to].boundary) { h.outside = true; continue; }  // the outside of the surface
      h.next = out[(at - 1 + m) % m];
    }
    std::vector<char> used(halfedges_.size(), 0);
    std::vector<int> bad;
    for (std::size_t i = 0; i < halfedges_.size(); ++i) {
      if (used[i] || halfedges_[i].twin < 0) continue;
      std::vector<int> orbit;
      int h = static_cast<int>(i);
      bool closed = false;
      while (h >= 0 && !used[h] && orbit.size() < 16) {
        orbit.push_back(h);
        used[h] = 1;
        h = halfedges_[h].next;
        if (h == static_cast<int>(i)) { closed = true; break; }
      }
      if (!closed) {
        if (h >= 0 && orbit.size() >= 16) bad.push_back(halfedges_[i].face), seedOrbit(draft, orbit);
        continue;  // an orbit along the boundary of the surface
      }
      if (orbit.size() == 4) {
        std::array<int, 4> q;
        for (int k = 0; k < 4; ++k) q[k] = halfedges_[orbit[k]].from;
        result.quads.quads.push_back(q);
        if (draft) {
          std::array<bool, 4> onBoundary;
          std::vector<int> footprint;
          for (int k = 0; k < 4; ++k) {
            const HalfEdge& e = halfedges_[orbit[k]];
            onBoundary[k] = e.twin >= 0 && halfedges_[e.twin].outside;
            footprint.insert(footprint.end(), e.faces.begin(), e.faces.end());
          }
          std::sort(footprint.begin(), footprint.end());
          footprint.erase(std::unique(footprint.begin(), footprint.end()), footprint.end());
          draft->quads.push_back(q);
          draft->boundaryEdge.push_back(onBoundary);
          draft->footprint.push_back(std::move(footprint));
        }
      } else {
        bad.push_back(halfedges_[i].face);
        seedOrbit(draft, orbit);
      }
    }
    if (!bad.empty()) addProblem(result, "non_quad_face", "grid faces that are not quads", bad);
    result.quads.positions.reserve(points_.size());
    for (const auto& g : points_) {
      result.quads.positions.push_back(g.position);
      result.quads.sourceFace.push_back(g.sourceFace);
      if (draft) {
        draft->positions.push_back(g.position);
        draft->sourceFace.push_back(g.sourceFace);
        draft->boundaryHalfedge.push_back(g.boundaryHalfedge);
        draft->boundaryParam.push_back(g.boundaryParam);
      }
    }
  }

  void seedOrbit(QuadDraft* draft, const std::vector<int>& orbit) {
    std::vector<int> faces;
    for (int h : orbit) faces.insert(faces.end(), halfedges_[h].faces.begin(), halfedges_[h].faces.end());
    addSeeds(draft, "non_quad_face", faces);
  }

  const Mesh& mesh_;
  const SeamlessMap& map_;
  std::vector<std::array<Mesh::HalfedgeHandle, 3>> he_;
  std::vector<std::array<int, 3>> vtx_;
  std::vector<char> flipped_;
  std::vector<GridPoint> points_;
  std::map<std::tuple<int, int, long, long>, int> index_;
  std::vector<HalfEdge> halfedges_;
  std::vector<Vec2> starts_;
};

}  // namespace

std::vector<QuadProblem> quadTopologyProblems(const Mesh& mesh, const QuadMesh& quads,
                                              const std::vector<QuadProblem>& repairs) {
  const MeshTopology input = meshTopology(mesh);  // loaded meshes have no unreferenced vertices
  const SurfaceTopology in{input.euler_characteristic, static_cast<int>(input.boundary_loops)};
  const SurfaceTopology out = surfaceTopology(quads.quads);
  std::vector<int> where;
  std::size_t whereCount = 0;
  for (const QuadProblem& p : repairs)
    if (p.count > whereCount) where = p.faces, whereCount = p.count;
  std::vector<QuadProblem> problems;
  auto add = [&](const std::string& kind, const std::string& message) {
    QuadProblem p;
    p.kind = kind;
    p.message = message + (whereCount ? " (the largest repair patch's region is listed)" : "");
    p.faces = where;
    p.count = whereCount;
    problems.push_back(p);
  };
  if (out.boundaryLoops != in.boundaryLoops)
    add("boundary_loop_lost", "repair patches closed holes of the input (boundary loops: " + std::to_string(out.boundaryLoops) +
                                  " in the quad mesh, " + std::to_string(in.boundaryLoops) + " in the input)");
  // Each boundary loop closed by a disk raises χ by 1; what is left, in pairs, is handles closed.
  const long handles = ((out.euler - in.euler) - (in.boundaryLoops - out.boundaryLoops)) / 2;
  if (out.euler != in.euler)
    add("topology_changed", std::string(handles > 0 ? "repair patches closed " + std::to_string(handles) +
                                                          (handles > 1 ? " handles" : " handle") + " of the input (tunnels filled) "
                                                    : "the quad mesh's topology differs from the input's ") +
                                "(Euler characteristic: " + std::to_string(out.euler) + " in the quad mesh, " + std::to_string(in.euler) +
                                " in the input)");
  return problems;
}

QuadExtractionResult extractQuads(const Mesh& mesh, const Geometry& geometry, const SeamlessMap& map,
                                  const ExtractQuadsOptions& options) {
  Timer timer;
  if (map.uv.size() != mesh.n_faces()) {
    QuadExtractionResult r;
    r.status = Status::invalid("seamless map has " + std::to_string(map.uv.size()) + " faces, mesh has " +
                               std::to_string(mesh.n_faces()));
    return r;
  }
  QuadDraft draft;
  QuadExtractionResult r;
  try {
    const SeamlessMap snapped = options.snap_to_integers ? snapToIntegers(mesh, map) : SeamlessMap();
    Extractor extractor(mesh, options.snap_to_integers ? snapped : map);
    r = extractor.run(options.repair ? &draft : nullptr);
  } catch (const std::exception& e) {
    r = QuadExtractionResult();
    r.status = Status::internal(std::string("extractQuads: ") + e.what());
    return r;
  }
  if (options.repair) {
    r.mapProblems = std::move(r.problems);
    r.problems.clear();
    // A clean grid needs no repair; otherwise cut out and close the bad regions.
    RepairQuadHolesOptions ro;
    ro.seed_rings = options.seed_rings;
    ro.keep_boundary_islands = options.keep_boundary_islands;
    RepairQuadHolesResult rep = repairQuadHoles(mesh, geometry, draft, ro);
    if (!rep.status.ok()) {
      r.status = rep.status;
      return r;
    }
    r.quads.positions = std::move(rep.positions);
    r.quads.sourceFace = std::move(rep.sourceFace);
    r.quads.quads = std::move(rep.quads);
    r.quads.patch = std::move(rep.patch);
    r.repairs = std::move(rep.repairs);
    r.problems = std::move(rep.unrepaired);
    // Only a valid mesh is compared (holes left open are already problems of their own).
    if (r.problems.empty())
      for (QuadProblem& p : quadTopologyProblems(mesh, r.quads, r.repairs)) r.problems.push_back(std::move(p));
  }
  if (r.quads.patch.size() != r.quads.quads.size()) r.quads.patch.assign(r.quads.quads.size(), -1);  // no repair ran
  r.seconds = timer.seconds();
  return r;
}

}  // namespace mf
