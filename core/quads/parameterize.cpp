#include "core/quads/parameterize.h"

#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>

#include "core/common/timer.h"
#include "core/linalg/supernodal_cholesky.h"

namespace mf {

namespace {

using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using Triplet = Eigen::Triplet<double>;
using Term = std::pair<int, double>;
using Row = std::vector<Term>;

constexpr double kStiffenFactor = 4;   // stiffness multiplier per stiffening round on folded faces and their neighbours
constexpr double kMaxStiffness = 256;  // cap: beyond it the energy's conditioning suffers more than the folds gain
constexpr double kMinAreaRatio = 1e-3; // uv area below this fraction of the target area counts as a fold (collapse)
// Constraint coefficients are sums of products of 0/±1 rotation entries and quotients by unit
// pivots, so they are small integers or simple fractions; anything below kZero is cancellation.
constexpr double kZero = 1e-12;
// A value within kIntegral of an integer is that integer (it is a sum of a few integers times
// small integer coefficients, so exact up to a few ulps of |uv| ≲ 1e6).
constexpr double kIntegral = 1e-6;
// Trial integers on each side of a rounded unknown when the nearest ones fold faces.
constexpr int kMaxRoundingReach = 2;
// A K entry updated in place (a binary search in its column) against one accumulated by the sparse
// triple product: the in-place update is taken while it touches fewer than 1/kSearchCost of the
// entries the whole product would.
constexpr double kSearchCost = 4;
// A low-rank re-solve whose relative residual ‖r − K y‖/‖r‖ is above kLowRankResidual and above
// kLowRankFloors times its rounding floor ε‖|K||y| + |b|‖/‖r‖ gets steps of iterative refinement
// (at most kLowRankRefinements, while they gain); still above both after them, the system is
// factorized instead (ParameterizeOptions::low_rank_stiffening).
constexpr double kLowRankResidual = 1e-14;
constexpr double kLowRankFloors = 4;
constexpr int kLowRankRefinements = 3;
// Feature edges this many vertex rings around a face folded in the continuous map lose their
// iso-line constraint (ParameterizeOptions::iso_relaxation_rounds): the fold's own ring, and one
// more so that the freed curve piece can turn away from the field's incompatible stretch.
constexpr int kRelaxRings = 1;
// After rounding the folds sit around the singular points and curve iso-lines rounding moved: the
// curve is freed a ring further out, or the next rounding folds its neighbours instead.
constexpr int kRelaxRingsAfterRounding = 2;

int cornerOf(const Mesh& mesh, Mesh::HalfedgeHandle h) {
  auto f = mesh.face_handle(h);
  auto h0 = mesh.halfedge_handle(f);
  if (h == h0) return 0;
  if (h == mesh.next_halfedge_handle(h0)) return 1;
  return 2;
}

// Wedges: the corners around a vertex between two consecutive cut (or boundary) edges share one uv.
struct Wedges {
  std::vector<int> ofCorner;  // 3·face + corner → wedge
  int count = 0;
};

Wedges buildWedges(const Mesh& mesh, const EdgeData<bool>& cut) {
  Wedges w;
  w.ofCorner.assign(3 * mesh.n_faces(), -1);
  for (auto vh : mesh.vertices()) {
    // Start at the first outgoing halfedge counter-clockwise after a boundary or a cut edge.
    // (At a boundary vertex, the fan must start right after the boundary, or the corners between the
    // boundary and the first cut would never be reached.)
    Mesh::HalfedgeHandle start;
    for (int pass = 0; pass < 2 && !start.is_valid(); ++pass)
      for (auto oh : mesh.voh_range(vh)) {
        if (mesh.is_boundary(oh)) continue;
        auto cwSide = mesh.opposite_halfedge_handle(oh);  // face clockwise of oh, across edge(oh)
        if (pass == 0 ? mesh.is_boundary(cwSide) : cut[mesh.edge_handle(oh).idx()]) {
          start = oh;
          break;
        }
      }
    if (!start.is_valid())
      for (auto oh : mesh.voh_range(vh))
        if (!mesh.is_boundary(oh)) { start = oh; break; }
    if (!start.is_valid()) continue;  // isolated vertex (the loader removes those)
    int wedge = w.count++;
    auto h = start;
    do {
      w.ofCorner[3 * mesh.face_handle(h).idx() + cornerOf(mesh, h)] = wedge;
      auto next = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));
      if (mesh.is_boundary(next) || next == start) break;
      if (cut[mesh.edge_handle(next).idx()]) wedge = w.count++;
      h = next;
    } while (true);
  }
  return w;
}

// Sparse Gaussian elimination of homogeneous linear equalities Σ_j c_j x_j = 0 between variables
// that are integer or continuous (MIQ's elimination of the seam and iso-line constraints). Each
// eliminated variable keeps its expression over the variables still free: when a free variable is
// eliminated it is substituted into every expression that uses it, so at the end x = P y with y
// the free variables. Pivots, in order of preference: a continuous variable with coefficient ±1,
// any continuous variable, an integer variable with coefficient ±1, any integer variable (fewest
// uses first, to keep the substitutions cheap). An integer variable is then eliminated only in
// terms of integer variables whenever its constraint allows it, and "implied" records when its
// expression is an integer combination of free integers (then it is an integer once they are).
class Eliminator {
 public:
  explicit Eliminator(const std::vector<char>& integer)
      : integer_(integer), expr_(integer.size()), users_(integer.size()), elim_(integer.size(), 0),
        implied_(integer.size(), 1), acc_(integer.size(), 0.0), mark_(integer.size(), 0) {}

  // With deferIntegerRows, an equation that holds integer variables only once the earlier ones are
  // substituted (a seam's translations meeting at a cut-graph junction, an iso-line crossing a seam)
  // is set aside by add() and eliminated in finish(), shortest first (see finish()).
  void setDeferIntegerRows(bool defer) { deferIntegerRows_ = defer; }

  // Imposes Σ c x = 0. Returns false when it is implied by the earlier ones (reduces to 0 = 0).
  bool add(const Row& row) {
    for (auto [v, c] : row) substituteInto(v, c);
    Row r = collect();
    if (r.empty()) return false;
    if (deferIntegerRows_) {
      bool continuous = false;
      for (auto [j, c] : r) continuous = continuous || !integer_[j];
      if (!continuous) {
        deferred_.push_back(std::move(r));
        return true;
      }
    }
    return eliminate(std::move(r));
  }

  // Eliminates the deferred equations (integer variables only), a Markowitz-style greedy order: the
  // equation that is shortest after substituting the eliminations so far goes next (its pivot then
  // has the fewest uses, as in add()). The equations among the translations of seams meeting at the
  // cut graph's junctions are a Kirchhoff system over a tree with a thousand leaves on a scan
  // (dragon: ~1,000 singularities): a junction's translation is the sum over its subtree's cones
  // whatever the order, so the longest expression stays ~1,000 terms (measured: 978 in mesh order,
  // 991 deferred), though nnz(P) falls by a fifth (ParameterizeOptions::defer_integer_constraints).
  void finish() {
    using Entry = std::pair<std::size_t, std::size_t>;  // (length when last seen, index in deferred_)
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    for (std::size_t q = 0; q < deferred_.size(); ++q) queue.push({deferred_[q].size(), q});
    while (!queue.empty()) {
      auto [seen, q] = queue.top();
      queue.pop();
      for (auto [v, c] : deferred_[q]) substituteInto(v, c);
      Row r = collect();
      if (r.empty()) continue;
      if (r.size() > seen && !queue.empty() && r.size() > queue.top().first) {
        deferred_[q] = std::move(r);  // grew since: back in line with its current length
        queue.push({deferred_[q].size(), q});
        continue;
      }
      eliminate(std::move(r));
      deferred_[q].clear();
    }
    deferred_.clear();
  }

 private:
  // Eliminates one variable of the substituted equation r (non-empty).
  bool eliminate(Row r) {
    int best = -1, bestCat = 4;
    std::size_t bestUses = 0;
    double bestAbs = 0;
    for (auto [j, c] : r) {
      bool unit = std::abs(std::abs(c) - 1) < kZero;
      int cat = (integer_[j] ? 2 : 0) + (unit ? 0 : 1);
      double a = std::abs(c);
      std::size_t uses = users_[j].size();
      if (cat < bestCat || (cat == bestCat && (cat % 2 ? a > bestAbs : uses < bestUses)))
        best = j, bestCat = cat, bestUses = uses, bestAbs = a;
    }
    double cp = 0;
    for (auto [j, c] : r)
      if (j == best) cp = c;
    Row e;
    for (auto [j, c] : r)
      if (j != best) e.push_back({j, -c / cp});
    // Substitute the pivot into every expression that uses it.
    for (int q : users_[best]) {
      double a = 0;
      for (auto [j, c] : expr_[q])
        if (j == best) a = c;
      if (a == 0) continue;  // a stale use
      for (auto [j, c] : expr_[q]) {
        mark_[j] = 2;  // old term (2: do not register q again)
        if (j != best) add(j, c);
      }
      for (auto [j, c] : e) add(j, a * c);
      Row updated = collectRegistering(q);
      expr_[q] = std::move(updated);
      implied_[q] = !integer_[q] || integerCombination(expr_[q]);
    }
    users_[best].clear();
    users_[best].shrink_to_fit();
    elim_[best] = 1;
    for (auto [j, c] : e) users_[j].push_back(best);
    implied_[best] = !integer_[best] || integerCombination(e);
    expr_[best] = std::move(e);
    return true;
  }


 public:
  bool eliminated(int v) const { return elim_[v] != 0; }
  const Row& expression(int v) const { return expr_[v]; }
  bool implied(int v) const { return implied_[v] != 0; }

 private:
  void add(int j, double c) {
    if (!mark_[j]) {
      mark_[j] = 1;
      touched_.push_back(j);
    } else if (mark_[j] == 2) {
      mark_[j] = 3;
      touched_.push_back(j);
    }
    acc_[j] += c;
  }
  void substituteInto(int v, double c) {
    if (elim_[v])
      for (auto [j, a] : expr_[v]) add(j, c * a);
    else
      add(v, c);
  }
  Row collect() {
    Row r;
    for (int j : touched_) {
      if (std::abs(acc_[j]) > kZero) r.push_back({j, acc_[j]});
      acc_[j] = 0;
      mark_[j] = 0;
    }
    touched_.clear();
    std::sort(r.begin(), r.end());
    return r;
  }
  // As collect(), and registers q as a user of the variables that are new in its expression
  // (mark 1: touched only by the substituted expression); clears the old-term marks (2, 3).
  Row collectRegistering(int q) {
    for (int j : touched_)
      if (mark_[j] == 1 && std::abs(acc_[j]) > kZero) users_[j].push_back(q);
    for (auto& [j, c] : expr_[q]) mark_[j] = mark_[j] == 2 ? 0 : mark_[j];
    return collect();
  }
  bool integerCombination(const Row& e) const {
    for (auto [j, c] : e)
      if (!integer_[j] || std::abs(c - std::round(c)) > 1e-9) return false;
    return true;
  }

  std::vector<char> integer_;
  std::vector<Row> expr_;
  std::vector<std::vector<int>> users_;
  std::vector<char> elim_, implied_;
  std::vector<double> acc_;
  std::vector<char> mark_;
  std::vector<int> touched_;
  bool deferIntegerRows_ = false;
  std::vector<Row> deferred_;
};

}  // namespace

ParameterizeResult parameterize(const Mesh& mesh, const Geometry& geometry, const CutGraph& inputCut,
                                const ParameterizeOptions& options, const ProgressCallback& progress) {
  Timer timer;
  ParameterizeResult result;
  const int nF = static_cast<int>(mesh.n_faces()), nE = static_cast<int>(mesh.n_edges());
  if (nF == 0) {
    result.status = Status::invalid("parameterization: the mesh has no faces");
    return result;
  }

  // Grid spacing h: uv = F⁻¹ x / h, so #quads ≈ Σ_t |t| / (h² |det F_t|).
  double paramArea = 0;
  for (int t = 0; t < nF; ++t) paramArea += geometry.area[t] / std::abs(inputCut.frame[t].determinant());
  double h;
  if (options.quad_size) {
    h = *options.quad_size;
  } else {
    long target = options.target_quads ? *options.target_quads
                                       : std::max<long>(options.default_min_quads,
                                                   nF / std::max<long>(1, options.default_faces_per_quad));
    h = std::sqrt(paramArea / static_cast<double>(target));
  }
  if (!(h > 0) || !std::isfinite(h)) {
    result.status = Status::invalid("quad density gives a non-positive grid spacing");
    return result;
  }
  result.gridSpacing = h;

  // Opposite singularity pairs closer than cancel_pairs_within grid cells are cancelled (see
  // cancelSingularityPairs): an edge's length in cells is its length over the mean cell size
  // h·sqrt|det F| of its faces (uv = F⁻¹x/h).
  CutGraphResult adjusted;
  const bool adjust = options.cancel_pairs_within > 0;
  if (adjust) {
    EdgeData<double> cells(nE, 0.0);
    for (auto eh : mesh.edges()) {
      double cell = 0;
      int n = 0;
      for (int k = 0; k < 2; ++k) {
        auto hh = mesh.halfedge_handle(eh, k);
        if (mesh.is_boundary(hh)) continue;
        cell += h * std::sqrt(std::abs(inputCut.frame[mesh.face_handle(hh).idx()].determinant()));
        ++n;
      }
      cells[eh.idx()] = geometry.length[eh.idx()] / std::max(cell / std::max(n, 1), 1e-300);
    }
    adjusted = cancelSingularityPairs(mesh, geometry, inputCut, cells, options.cancel_pairs_within);
    if (!adjusted.status.ok()) {
      result.status = adjusted.status;
      return result;
    }
    result.cancelledSingularityPairs = adjusted.cancelledPairs;
  }
  const CutGraph& cut = adjust ? adjusted.cut : inputCut;
  result.singularity = cut.singularity;

  Wedges wedges = buildWedges(mesh, cut.cut);
  for (int w : wedges.ofCorner)
    if (w < 0) {
      result.status = Status::internal("a face corner belongs to no wedge (non-manifold vertex?)");
      return result;
    }
  // Variables x: the uv of every wedge (2w + k), then the translation of every cut edge
  // (nXw + 2c + k, c = the cut edge's rank).
  const int nXw = 2 * wedges.count;
  std::vector<int> cutRank(nE, -1);
  int nCut = 0;
  for (int e = 0; e < nE; ++e)
    if (cut.cut[e]) cutRank[e] = nCut++;
  const int nX = nXw + 2 * nCut;
  auto uvar = [&](int face, int corner, int k) { return 2 * wedges.ofCorner[3 * face + corner] + k; };
  auto tvar = [&](int e, int k) { return nXw + 2 * cutRank[e] + k; };
  std::vector<char> integer(nX, 0);
  std::vector<char> singularVar(nX, 0);
  for (int i = nXw; i < nX; ++i) integer[i] = 1;  // seam translations
  for (auto vh : mesh.vertices()) {
    if (cut.singularity[vh.idx()] == 0) continue;
    for (auto oh : mesh.voh_range(vh)) {  // every wedge of a singular vertex sits on an integer point
      if (mesh.is_boundary(oh)) continue;
      int f = mesh.face_handle(oh).idx(), c = cornerOf(mesh, oh);
      for (int k = 0; k < 2; ++k) integer[uvar(f, c, k)] = singularVar[uvar(f, c, k)] = 1;
    }
  }

  // Seams: u_f1 = R u_f0 + t_e at both endpoints of every cut edge.
  std::vector<Row> constraints;
  for (int e = 0; e < nE; ++e) {
    if (!cut.cut[e]) continue;
    Mesh::EdgeHandle eh(e);
    auto h0 = mesh.halfedge_handle(eh, 0), h1 = mesh.halfedge_handle(eh, 1);
    int f0 = mesh.face_handle(h0).idx(), f1 = mesh.face_handle(h1).idx();
    Mat2 R = quarterTurnMatrix(cut.rotation[e]);
    // Endpoint A = from(h0): corner of h0 in f0, of next(h1) in f1; B = to(h0): next(h0) in f0, h1 in f1.
    int wA0 = wedges.ofCorner[3 * f0 + cornerOf(mesh, h0)];
    int wB0 = wedges.ofCorner[3 * f0 + cornerOf(mesh, mesh.next_halfedge_handle(h0))];
    int wA1 = wedges.ofCorner[3 * f1 + cornerOf(mesh, mesh.next_halfedge_handle(h1))];
    int wB1 = wedges.ofCorner[3 * f1 + cornerOf(mesh, h1)];
    for (auto [w1, w0] : {std::make_pair(wA1, wA0), std::make_pair(wB1, wB0)})
      for (int k = 0; k < 2; ++k) {
        Row r{{2 * w1 + k, 1.0}, {tvar(e, k), -1.0}};
        for (int j = 0; j < 2; ++j)
          if (R(k, j) != 0) r.push_back({2 * w0 + j, -R(k, j)});
        constraints.push_back(std::move(r));
      }
  }
  if (options.align_features) {
    // Each feature / boundary edge keeps constant the uv coordinate k the frame is most transverse
    // to. Two edges of one face with the same k would collapse the face onto a line (a curve that
    // turns inside a face, an ear at a corner): edges are taken best-aligned first, and an edge whose
    // k is already held constant by another edge of one of its faces is left unconstrained.
    struct IsoEdge {
      int e, f, ca, cb, k;
      double misalignment;  // |along-coordinate of the transverse direction| / |along|: 0 = exact
      std::array<std::pair<int, int>, 2> faceK;  // (face, k in that face's frame) for both sides
    };
    std::vector<IsoEdge> iso;
    result.curveEdgeState.assign(nE, kCurveEdgeIsoLine);
    auto edgeK = [&](int f, Mesh::HalfedgeHandle hh, double* mis) {
      int a = cornerOf(mesh, hh), b = cornerOf(mesh, mesh.next_halfedge_handle(hh));
      Vec2 d = cut.frame[f].inverse() * (geometry.cornerUV[f][b] - geometry.cornerUV[f][a]);
      int k = std::abs(d.x()) < std::abs(d.y()) ? 0 : 1;  // the coordinate constant along the edge
      if (mis) *mis = std::abs(d[k]) / std::max(std::abs(d[1 - k]), 1e-300);
      return k;
    };
    for (int e = 0; e < nE; ++e) {
      Mesh::EdgeHandle eh(e);
      if (!geometry.boundary[e] && !geometry.feature[e]) continue;
      if (!geometry.boundary[e] && e < static_cast<int>(options.free_feature_edges.size()) && options.free_feature_edges[e]) {
        result.curveEdgeState[e] = kCurveEdgeFreed;
        continue;
      }
      auto he = mesh.halfedge_handle(eh, 0);
      if (mesh.is_boundary(he)) he = mesh.opposite_halfedge_handle(he);
      IsoEdge ie;
      ie.e = e;
      ie.f = mesh.face_handle(he).idx();
      ie.ca = cornerOf(mesh, he);
      ie.cb = cornerOf(mesh, mesh.next_halfedge_handle(he));
      ie.k = edgeK(ie.f, he, &ie.misalignment);
      ie.faceK = {std::make_pair(ie.f, ie.k), std::make_pair(-1, 0)};
      auto oh = mesh.opposite_halfedge_handle(he);
      if (!mesh.is_boundary(oh)) {
        int g = mesh.face_handle(oh).idx();
        // The same coordinate seen from g: the transition across e rotates by r_e quarter turns.
        ie.faceK[1] = {g, cut.rotation[e] % 2 ? 1 - ie.k : ie.k};
      }
      iso.push_back(ie);
    }
    std::stable_sort(iso.begin(), iso.end(), [](const IsoEdge& a, const IsoEdge& b) { return a.misalignment < b.misalignment; });
    std::vector<std::array<char, 2>> held(nF, {0, 0});
    for (const IsoEdge& ie : iso) {
      bool collapses = false;
      for (auto [f, k] : ie.faceK)
        if (f >= 0 && held[f][k]) collapses = true;
      if (collapses) {
        ++result.droppedIsoLines;
        result.curveEdgeState[ie.e] = kCurveEdgeDropped;
        continue;
      }
      for (auto [f, k] : ie.faceK)
        if (f >= 0) held[f][k] = 1;
      ++result.isoLineEdges;
      int a = uvar(ie.f, ie.ca, ie.k), b = uvar(ie.f, ie.cb, ie.k);
      integer[a] = integer[b] = 1;
      constraints.push_back(Row{{a, 1.0}, {b, -1.0}});
    }
  }

  // Eliminate the seams and iso-lines: x = P y.
  Timer tEliminate;
  Eliminator elim(integer);
  elim.setDeferIntegerRows(options.defer_integer_constraints);
  for (const Row& r : constraints) elim.add(r);
  elim.finish();
  constraints.clear();
  constraints.shrink_to_fit();
  std::vector<int> yOf(nX, -1), xOf;
  for (int i = 0; i < nX; ++i)
    if (!elim.eliminated(i)) yOf[i] = static_cast<int>(xOf.size()), xOf.push_back(i);
  const int nY = static_cast<int>(xOf.size());
  result.freeVariables = nY;
  SpMat P(nXw, nY);
  {
    std::vector<Triplet> pt;
    for (int i = 0; i < nXw; ++i) {
      if (yOf[i] >= 0) {
        pt.emplace_back(i, yOf[i], 1.0);
      } else {
        for (auto [j, c] : elim.expression(i)) pt.emplace_back(i, yOf[j], c);
      }
    }
    P.setFromTriplets(pt.begin(), pt.end());
    result.eliminationTerms = P.nonZeros();
    for (int i = 0; i < nXw; ++i)
      result.longestExpression = std::max<int>(result.longestExpression, yOf[i] >= 0 ? 1 : static_cast<int>(elim.expression(i).size()));
  }
  result.eliminateSeconds = tEliminate.seconds();
  auto xValue = [&](int i, const Eigen::VectorXd& y) {
    if (yOf[i] >= 0) return y[yOf[i]];
    double v = 0;
    for (auto [j, c] : elim.expression(i)) v += c * y[yOf[j]];
    return v;
  };
  std::vector<int> intY;  // free integer unknowns, in y
  std::vector<char> singularY(nY, 0);
  for (int j = 0; j < nY; ++j)
    if (integer[xOf[j]]) intY.push_back(j), singularY[j] = singularVar[xOf[j]];
  result.freeIntegers = static_cast<int>(intY.size());

  // Energy (Eq. 9): Σ_t s_t |t| ‖J_t − F_t⁻¹/h‖²_F, J_t = Σ_c u_c ∇φ_cᵀ (linear in the corner uvs).
  // s_t = 1, raised on folded faces by the stiffening below (Bommes et al. 2009, Sec. 5).
  std::vector<std::array<Vec2, 3>> grads(nF);
  for (int t = 0; t < nF; ++t) {
    const auto& p = geometry.cornerUV[t];
    double A2 = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    for (int c = 0; c < 3; ++c) {
      Vec2 d = p[(c + 2) % 3] - p[(c + 1) % 3];
      grads[t][c] = Vec2(-d.y(), d.x()) / A2;
    }
  }
  std::vector<double> stiffness(nF, 1.0);
  // Gauge: the map is defined up to a translation per chart, i.e. per connected piece of the mesh
  // cut open along the seams (one per connected component for a cut graph; one more for every
  // closed loop a cancelled singularity pair adds to the cut — the seams' translations absorb the
  // piece's). A weak spring on one wedge of each (not a hard pin, which would fight the integer
  // conditions once they fix the translation) keeps the system definite; its pull is 1e-8 of the
  // energy's mean stiffness.
  std::vector<int> gaugeVars;
  {
    std::vector<int> component(nF, -1);
    for (int seed = 0; seed < nF; ++seed) {
      if (component[seed] >= 0) continue;
      std::vector<int> stack{seed};
      component[seed] = seed;
      while (!stack.empty()) {
        int t = stack.back();
        stack.pop_back();
        for (auto fh : mesh.fh_range(Mesh::FaceHandle(t))) {
          auto oh = mesh.opposite_halfedge_handle(fh);
          if (mesh.is_boundary(oh) || cut.cut[mesh.edge_handle(fh).idx()]) continue;
          int s = mesh.face_handle(oh).idx();
          if (component[s] < 0) component[s] = seed, stack.push_back(s);
        }
      }
      for (int k = 0; k < 2; ++k) gaugeVars.push_back(uvar(seed, 0, k));
    }
  }
  SpMat K;
  Eigen::VectorXd b;
  double meanDiag = 0;
  // Face t's part of Eq. 9 in x: for each coordinate a, Σ_{c,d} w_t H_t[c][d] x_{c,a} x_{d,a} with
  // H_t[c][d] = ∇φ_c·∇φ_d, and the linear term w_t Σ_c (∇φ_c · row a of the target) x_{c,a}. K = Pᵀ H P
  // and b = Pᵀ rhs are linear in the stiffness s_t, so a change of a few faces' stiffness (the
  // stiffening rounds) is added face by face (Pᵀ_t H_t P_t over those faces' P rows) into K's fixed
  // pattern instead of forming the sparse triple product again (ParameterizeOptions::incremental_assembly).
  using RowMajorSpMat = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
  std::vector<double> assembledStiffness;  // the s_t that K and b hold (kept for the incremental assembly)
  std::vector<double> systemStiffness;     // the same, whichever way K was assembled (the low-rank re-solves' reference)
  std::vector<double> faceCost;            // per face: entries of K its update touches (see assemble)
  double totalFaceCost = 0;
  RowMajorSpMat Prow;                      // P by rows, for the face updates
  auto facePart = [&](int t, Eigen::Matrix3d& Ht, std::array<Vec2, 3>& rt) {
    const auto& grad = grads[t];
    Mat2 target = cut.frame[t].inverse() / h;
    for (int c = 0; c < 3; ++c) {
      for (int d = 0; d < 3; ++d) Ht(c, d) = grad[c].dot(grad[d]);
      for (int a = 0; a < 2; ++a) rt[c][a] = grad[c].dot(target.row(a).transpose());
    }
  };
  // Adds `delta` (a change of w_t = |t| s_t) times face t's part to K and b; false when K's pattern
  // lacks an entry (it cannot, P's rows of one face couple in PᵀHP; checked all the same).
  auto addFace = [&](int t, double delta) -> bool {
    Eigen::Matrix3d Ht;
    std::array<Vec2, 3> rt;
    facePart(t, Ht, rt);
    const RowMajorSpMat& Pr = Prow;
    for (int a = 0; a < 2; ++a)
      for (int c = 0; c < 3; ++c) {
        const int i = uvar(t, c, a);
        for (RowMajorSpMat::InnerIterator pi(Pr, i); pi; ++pi) {
          b[pi.col()] += delta * rt[c][a] * pi.value();
          for (int d = 0; d < 3; ++d) {
            const int j = uvar(t, d, a);
            const double hcd = delta * Ht(c, d) * pi.value();
            for (RowMajorSpMat::InnerIterator pj(Pr, j); pj; ++pj) {
              // K(pi.col(), pj.col()) += hcd · P(j, pj.col()): look the entry up in column pj.col().
              const int col = static_cast<int>(pj.col()), row = static_cast<int>(pi.col());
              const int* begin = K.innerIndexPtr() + K.outerIndexPtr()[col];
              const int* end = K.innerIndexPtr() + K.outerIndexPtr()[col + 1];
              const int* at = std::lower_bound(begin, end, row);
              if (at == end || *at != row) return false;
              K.valuePtr()[at - K.innerIndexPtr()] += hcd * pj.value();
            }
          }
        }
      }
    return true;
  };
  auto assemble = [&]() -> bool {
    Timer tAssemble;
    struct AddTime {
      Timer& t;
      double& into;
      ~AddTime() { into += t.seconds(); }
    } addAssemble{tAssemble, result.assembleSeconds};
    // A face's update touches (Σ_c |row of P|)² entries of K per coordinate, each found by a binary
    // search; the triple product PᵀHP costs about the sum of that over all faces without the
    // searches. Where seams carry long expressions (a scan's thousand-singularity cut graph: wedge
    // coordinates of 1,000 terms), the changed faces alone can cost more than forming K again.
    double changedCost = 0;
    if (options.incremental_assembly && !assembledStiffness.empty()) {
      if (faceCost.empty()) {
        faceCost.assign(nF, 0.0);
        for (int t = 0; t < nF; ++t)
          for (int a = 0; a < 2; ++a) {
            double terms = 0;
            for (int c = 0; c < 3; ++c) {
              const int i = uvar(t, c, a);
              terms += Prow.outerIndexPtr()[i + 1] - Prow.outerIndexPtr()[i];
            }
            faceCost[t] += terms * terms;
          }
        totalFaceCost = 0;
        for (double c : faceCost) totalFaceCost += c;
      }
      for (int t = 0; t < nF; ++t)
        if (stiffness[t] != assembledStiffness[t]) changedCost += faceCost[t];
    }
    if (options.incremental_assembly && !assembledStiffness.empty() && kSearchCost * changedCost < totalFaceCost) {
      bool ok = true;
      for (int t = 0; t < nF && ok; ++t)
        if (stiffness[t] != assembledStiffness[t])
          ok = addFace(t, geometry.area[t] * (stiffness[t] - assembledStiffness[t]));
      if (ok) {
        assembledStiffness = stiffness;
        systemStiffness = stiffness;
        return true;
      }
      assembledStiffness.clear();  // a missing entry (never seen): assemble from scratch below
    }
    std::vector<Triplet> ht;
    ht.reserve(static_cast<std::size_t>(18) * nF + gaugeVars.size());
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nXw);
    for (int t = 0; t < nF; ++t) {
      Eigen::Matrix3d Ht;
      std::array<Vec2, 3> rt;
      facePart(t, Ht, rt);
      double w = geometry.area[t] * stiffness[t];
      for (int a = 0; a < 2; ++a)
        for (int c = 0; c < 3; ++c) {  // residual = Σ_c grad[c][b] · u_c[a] − target(a, b)
          int i = uvar(t, c, a);
          rhs[i] += w * rt[c][a];
          for (int d = 0; d < 3; ++d) ht.emplace_back(i, uvar(t, d, a), w * Ht(c, d));
        }
    }
    if (meanDiag == 0) {
      double s = 0;
      for (const Triplet& tr : ht)
        if (tr.row() == tr.col()) s += tr.value();
      meanDiag = s / std::max(1, nXw);
      if (!(meanDiag > 0) || !std::isfinite(meanDiag)) return false;
    }
    for (int i : gaugeVars) ht.emplace_back(i, i, 1e-8 * meanDiag);
    SpMat H(nXw, nXw);
    H.setFromTriplets(ht.begin(), ht.end());
    SpMat PtH = P.transpose() * H;
    K = PtH * P;
    K.makeCompressed();
    b = P.transpose() * rhs;
    if (options.incremental_assembly) {
      if (Prow.rows() == 0) Prow = RowMajorSpMat(P);
      assembledStiffness = stiffness;
    }
    systemStiffness = stiffness;
    return true;
  };
  if (!assemble()) {
    result.status = Status::invalid("parameterization energy is degenerate (zero-area faces?)");
    return result;
  }

  // The reduced system with the rounded unknowns fixed: their rows and columns are replaced by the
  // diagonal (values zeroed, pattern kept, so the symbolic analysis is done once).
  std::vector<char> fixed(nY, 0);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(nY);
  CholeskyOptions cholOptions;
  cholOptions.threads = std::max(1, options.threads);
  SupernodalCholesky<double> chol(cholOptions);
  std::vector<int> analyzedOuter, analyzedInner;
  // Pending roundings since the last factorization: q_j, the constrained response w_j to fixing
  // q_j (w_j = M_{j−1} e_{q_j} with M_j the inverse restricted by the j first fixings), w_j[q_j].
  std::vector<int> pendingVar;
  std::vector<Eigen::VectorXd> pendingW;
  std::vector<double> pendingD;
  int solves = 0, backSolves = 0;
  int factorGeneration = 0;  // changes whenever chol holds another factor (the trial block cache checks it)
  Status solveStatus;
  // What chol factorizes: A0, the system of factoredStiffness with factoredFixed fixed. A low-rank
  // re-solve (solveLowRank) leaves chol as it is and y the solution of the current system, so
  // factorIsCurrent is false until the next factorization; whoever solves with chol itself (the
  // trial roundings) factorizes first (ensureFactor).
  std::vector<double> factoredStiffness;
  std::vector<char> factoredFixed;
  bool factorIsCurrent = false;
  // The Woodbury correction's columns since the last factorization: lowRankX[k] is the wedge
  // coordinate x_i whose row of P (fixed unknowns left out) is U's column k; lowRankW = Uᵀ A0⁻¹ U.
  std::vector<int> lowRankX;
  std::vector<int> lowRankColumn(options.low_rank_stiffening ? nXw : 0, -1);
  std::vector<std::vector<std::pair<int, double>>> lowRankV;  // L⁻¹ΠU, sparse columns (pivot-order rows)
  Eigen::MatrixXd lowRankW;                                    // VᵀV = Uᵀ A0⁻¹ U
  auto solveFull = [&]() -> bool {
    Timer tSolve;
    struct AddTime {
      Timer& t;
      double& into;
      ~AddTime() { into += t.seconds(); }
    } addSolve{tSolve, result.factorizeSeconds};
    SpMat A = K;
    Eigen::VectorXd yFixed = Eigen::VectorXd::Zero(nY);
    for (int j = 0; j < nY; ++j)
      if (fixed[j]) yFixed[j] = y[j];
    Eigen::VectorXd rhsA = b - K * yFixed;
    for (int c = 0; c < nY; ++c)
      for (SpMat::InnerIterator it(A, c); it; ++it) {
        int r = static_cast<int>(it.row());
        if (r == c) {
          if (fixed[c]) rhsA[c] = it.value() * y[c];
        } else if (fixed[r] || fixed[c]) {
          it.valueRef() = 0;
        }
      }
    std::vector<int> outer(A.outerIndexPtr(), A.outerIndexPtr() + nY + 1),
        inner(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
    if (!chol.factorized() || outer != analyzedOuter || inner != analyzedInner) {
      Timer tAnalyze;
      solveStatus = chol.analyzePattern(A);
      ++result.analyses;
      result.analyzeSeconds += tAnalyze.seconds();
      result.systemNonZeros = A.nonZeros();
      result.factorEntries = chol.factorEntries();
      result.factorFlops = chol.factorFlops();
      if (!solveStatus.ok()) return false;
      analyzedOuter = std::move(outer);
      analyzedInner = std::move(inner);
    }
    solveStatus = chol.factorize(A);
    ++solves;
    ++factorGeneration;
    factorIsCurrent = false;
    if (!solveStatus.ok()) return false;
    factoredStiffness = systemStiffness;
    factoredFixed = fixed;
    factorIsCurrent = true;
    for (int i : lowRankX) lowRankColumn[i] = -1;
    lowRankX.clear();
    lowRankV.clear();
    lowRankW.resize(0, 0);
    Eigen::VectorXd sol = chol.solve(rhsA);
    if (!sol.allFinite()) {
      solveStatus = Status::internal("parameterization solve gave non-finite values");
      return false;
    }
    for (int j = 0; j < nY; ++j)
      if (!fixed[j]) y[j] = sol[j];
    pendingVar.clear();
    pendingW.clear();
    pendingD.clear();
    return true;
  };
  // Low-rank re-solve (ParameterizeOptions::low_rank_stiffening): since the last factorization only
  // some faces' stiffness changed (no unknown was fixed or freed), so the system is A0 + U D Uᵀ with
  // U's columns the changed faces' rows of P (their wedge coordinates x_i; entries on the free
  // unknowns only, the fixed ones' rows and columns stay A0's diagonal) and D = Σ_t Δw_t H_t on those
  // coordinates (K and b are linear in the stiffness, see assemble). With the factor Π A0 Πᵀ = L Lᵀ,
  // V = L⁻¹ Π U and W = VᵀV = Uᵀ A0⁻¹ U, Woodbury's identity in the form that needs no D⁻¹ (D is
  // singular: each H_t has the constants in its kernel) reads
  //     (A0 + U D Uᵀ) y = r  ⇔  y = Πᵀ L⁻ᵀ (f − V s),  f = L⁻¹ Π r,  (I + D W) s = D Vᵀ f.
  // V needs forward halves only (forwardMany, trial_block columns per pass), and a column of U (one
  // to a few entries) stays zero off its elimination-tree paths, so V is kept sparse (igea: ~3,300
  // nonzeros a column of 268,700) and grown, with W, as the stiffened set grows; a re-solve is then
  // one forward and one backward pass over the factor whatever the rank. One step of iterative
  // refinement (the residual with the current K) follows when the relative residual is above
  // kLowRankResidual and its rounding floor: W carries A0's tiny gauge-spring eigenvalues (A0⁻¹ ~1e8/mean diagonal on the
  // charts' translations), which D's kernel cancels only up to rounding (hele_shaw: 4e-8 before,
  // 1e-16 after; igea 2e-15 without it). False when it does not apply or stays inaccurate (no factor, pending single
  // roundings, another fixed set, more than low_rank_max_columns columns): the caller factorizes.
  auto solveLowRank = [&]() -> bool {
    if (!options.low_rank_stiffening || !chol.factorized() || !pendingVar.empty() || fixed != factoredFixed) return false;
    Timer tLow;
    struct AddTime {
      Timer& t;
      double& into;
      ~AddTime() { into += t.seconds(); }
    } addLow{tLow, result.lowRankSeconds};
    std::vector<int> changed;
    for (int t = 0; t < nF; ++t)
      if (systemStiffness[t] != factoredStiffness[t]) changed.push_back(t);
    std::vector<int> fresh;  // wedge coordinates new to U
    for (int t : changed)
      for (int a = 0; a < 2; ++a)
        for (int c = 0; c < 3; ++c) {
          const int i = uvar(t, c, a);
          if (lowRankColumn[i] < 0) lowRankColumn[i] = static_cast<int>(lowRankX.size() + fresh.size()), fresh.push_back(i);
        }
    const int nOld = static_cast<int>(lowRankX.size()), nNew = static_cast<int>(fresh.size()), nAll = nOld + nNew;
    if (nAll > options.low_rank_max_columns) {
      for (int i : fresh) lowRankColumn[i] = -1;
      return false;
    }
    if (Prow.rows() == 0) Prow = RowMajorSpMat(P);
    // V = L⁻¹ Π U for the new columns (forward halves only: a column of U has one to a few entries,
    // so it stays zero off their elimination-tree paths and most supernodes are skipped), kept
    // sparse; W = VᵀV grows by the new columns' inner products.
    std::vector<std::vector<std::pair<int, double>>> V = lowRankV;
    V.resize(nAll);
    Eigen::MatrixXd Wn(nAll, nAll);
    Wn.topLeftCorner(nOld, nOld) = lowRankW;
    const int block = std::max(1, options.trial_block);
    for (int start = 0; start < nNew; start += block) {
      const int end = std::min(nNew, start + block), width = end - start;
      Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nY, width);
      for (int k = start; k < end; ++k)
        for (RowMajorSpMat::InnerIterator it(Prow, fresh[k]); it; ++it)
          if (!fixed[it.col()]) B(it.col(), k - start) = it.value();
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> F = chol.forwardMany(B);
      result.lowRankColumns += width;
      for (int k = start; k < end; ++k) {
        auto& v = V[nOld + k];
        for (int row = 0; row < nY; ++row)
          if (F(row, k - start) != 0) v.push_back({row, F(row, k - start)});
      }
      // W(q, new) = V_qᵀ F for every column so far (the new ones' own sparse lists included; the
      // block's own inner products come out twice, once each way: the same sums, kept from its row q).
      for (int q = 0; q < nOld + end; ++q) {
        Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(width);
        for (auto [row, val] : V[q]) sum.noalias() += val * F.row(row);
        for (int k = start; k < end; ++k)
          if (q < nOld + start || q <= nOld + k) Wn(q, nOld + k) = Wn(nOld + k, q) = sum[k - start];
      }
    }
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(nAll, nAll);
    for (int t : changed) {
      Eigen::Matrix3d Ht;
      std::array<Vec2, 3> rt;
      facePart(t, Ht, rt);
      const double delta = geometry.area[t] * (systemStiffness[t] - factoredStiffness[t]);
      for (int a = 0; a < 2; ++a)
        for (int c = 0; c < 3; ++c)
          for (int d = 0; d < 3; ++d) D(lowRankColumn[uvar(t, c, a)], lowRankColumn[uvar(t, d, a)]) += delta * Ht(c, d);
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> capacitance(Eigen::MatrixXd::Identity(nAll, nAll) + D * Wn);
    // A'⁻¹ v = Πᵀ L⁻ᴴ (f − V s) with f = L⁻¹ Π v and (I + D W) s = D Vᵀ f: one forward and one
    // backward pass over the factor, whatever the rank.
    auto applyInverse = [&](const Eigen::VectorXd& v) {
      Eigen::MatrixXd f = chol.forwardMany(v);
      if (nAll > 0 && !changed.empty()) {
        Eigen::VectorXd g(nAll);
        for (int q = 0; q < nAll; ++q) {
          double sum = 0;
          for (auto [row, val] : V[q]) sum += val * f(row, 0);
          g[q] = sum;
        }
        const Eigen::VectorXd sq = capacitance.solve(D * g);
        for (int q = 0; q < nAll; ++q)
          for (auto [row, val] : V[q]) f(row, 0) -= val * sq[q];
      }
      return Eigen::VectorXd(chol.backwardMany(f).col(0));
    };
    Eigen::VectorXd yFixed = Eigen::VectorXd::Zero(nY);
    for (int j = 0; j < nY; ++j)
      if (fixed[j]) yFixed[j] = y[j];
    Eigen::VectorXd r = b - K * yFixed;
    for (int j = 0; j < nY; ++j)
      if (fixed[j]) r[j] = 0;  // A0 is diagonal there: zero in, zero out, the free part untouched
    auto residual = [&](const Eigen::VectorXd& sol) {
      Eigen::VectorXd res = r - K * sol;
      for (int j = 0; j < nY; ++j)
        if (fixed[j]) res[j] = 0;
      return res;
    };
    Eigen::VectorXd sol = applyInverse(r);
    const double rNorm = std::max(r.norm(), 1e-300);
    double rel = residual(sol).norm() / rNorm;
    // The rounding floor of the residual: ε ‖|K| |y| + |b|‖ / ‖r‖, what computing r − K y itself
    // may err by (a factorization's solve ends there too; igea at 5k quads: 2e-12).
    auto floorOf = [&](const Eigen::VectorXd& sol) {
      Eigen::VectorXd m = b.cwiseAbs();
      for (int c = 0; c < nY; ++c) {
        const double xc = std::abs(sol[c]);
        for (SpMat::InnerIterator it(K, c); it; ++it) m[it.row()] += std::abs(it.value()) * xc;
      }
      return std::numeric_limits<double>::epsilon() * m.norm() / rNorm;
    };
    const double floor = floorOf(sol);
    for (int step = 0; step < kLowRankRefinements && rel > std::max(kLowRankResidual, kLowRankFloors * floor); ++step) {
      const double before = rel;
      Eigen::VectorXd refined = sol + applyInverse(residual(sol));
      const double now = residual(refined).norm() / rNorm;
      if (!(now < before)) break;  // at the floor: nothing more to gain
      sol = std::move(refined);
      rel = now;
    }
    if (!sol.allFinite() || !(rel <= std::max(kLowRankResidual, kLowRankFloors * floor))) {  // less accurate than a factorization's: make one
      for (int i : fresh) lowRankColumn[i] = -1;
      return false;
    }
    result.lowRankResidual = std::max(result.lowRankResidual, rel / std::max(floor, 1e-300));
    for (int j = 0; j < nY; ++j)
      if (!fixed[j]) y[j] = sol[j];
    lowRankX.insert(lowRankX.end(), fresh.begin(), fresh.end());
    lowRankV = std::move(V);
    lowRankW = std::move(Wn);
    factorIsCurrent = changed.empty();
    ++result.lowRankSolves;
    return true;
  };
  // The factor of the current system, for whoever solves with chol itself (the trial roundings).
  auto ensureFactor = [&]() { return factorIsCurrent || solveFull(); };
  auto failed = [&](const std::string& when) {
    result.status = Status::internal("parameterization " + when + ": " + solveStatus.message);
    return result;
  };

  // Folded or degenerate faces of the map x = P y: uv area <= kMinAreaRatio · target (the corner
  // positions cornerUV are CCW in B̄_t, so sign det J = sign of the uv triangle's area).
  std::vector<double> targetArea(nF);
  for (int t = 0; t < nF; ++t) targetArea[t] = geometry.area[t] / (h * h * std::abs(cut.frame[t].determinant()));
  auto isFolded = [&](const Eigen::VectorXd& xw, int t) {
    Vec2 u0(xw[uvar(t, 0, 0)], xw[uvar(t, 0, 1)]), u1(xw[uvar(t, 1, 0)], xw[uvar(t, 1, 1)]),
        u2(xw[uvar(t, 2, 0)], xw[uvar(t, 2, 1)]);
    Vec2 a = u1 - u0, c = u2 - u0;
    return !(0.5 * (a.x() * c.y() - a.y() * c.x()) > kMinAreaRatio * targetArea[t]);
  };
  auto foldedFaces = [&](const Eigen::VectorXd& xw) {
    Timer tFold;
    std::vector<int> out;
    for (int t = 0; t < nF; ++t)
      if (isFolded(xw, t)) out.push_back(t);
    ++result.foldChecks;
    result.foldCheckSeconds += tFold.seconds();
    return out;
  };
  // Stiffening (Bommes et al. 2009, Sec. 5): raise the weight of folded faces and their neighbours
  // and re-solve, until no face is folded or `rounds` re-solves are spent. The constraints (and the
  // integers already rounded) stay; only the distortion moves to where it does no harm.
  // lowRank: the rounds may re-solve with the kept factor (solveLowRank) — only after rounding, where
  // nothing solves with the factor afterwards: before rounding, the trial roundings would need the
  // factor of the stiffened system and factorize it anyway (igea at 5k quads: 9 factorizations and
  // 2 low-rank re-solves against 10 factorizations, 1.0 s CPU more).
  auto stiffen = [&](int rounds, bool lowRank) -> int {
    std::vector<int> folded = foldedFaces(P * y);
    for (int round = 0; round < rounds && !folded.empty(); ++round) {
      std::vector<char> bump(nF, 0);
      for (int t : folded) {
        bump[t] = 1;
        for (auto ff : mesh.ff_range(Mesh::FaceHandle(t))) bump[ff.idx()] = 1;
      }
      std::vector<double> previous = stiffness;
      for (int t = 0; t < nF; ++t)
        if (bump[t]) stiffness[t] = std::min(stiffness[t] * kStiffenFactor, kMaxStiffness);
      assemble();
      if (!lowRank || !solveLowRank()) {
        if (!solveFull()) return -1;
        ++result.stiffeningSolves;
      }
      std::vector<int> now = foldedFaces(P * y);
      if (now.size() > folded.size()) {  // stiffening made it worse: back to the previous weights
        stiffness = std::move(previous);
        assemble();
        if (!lowRank || !solveLowRank()) {
          if (!solveFull()) return -1;
          ++result.stiffeningSolves;
        }
        break;
      }
      folded = std::move(now);
    }
    return static_cast<int>(folded.size());
  };

  if (reportProgress(progress, "parameterization", 0.0, "continuous solve")) {
    result.status = Status::cancelled();
    return result;
  }
  if (!solveFull()) return failed("continuous solve");
  result.foldsBeforeRounding = static_cast<int>(foldedFaces(P * y).size());
  // Relaxation (ParameterizeOptions::iso_relaxation_rounds): the feature edges within kRelaxRings
  // vertex rings of `folded` faces lose their iso-line; the options for solving again, or nothing
  // when no such edge is left. A frame field of a customized metric need not be integrable (the
  // paper's Sec. 6, Myles & Zorin 2013): where the free map would turn away from a curve, pinning
  // it there folds the map widely, and where singularities crowd a curve the rounding of its
  // iso-line folds their neighbourhood. Boundaries always stay iso-lines.
  auto relaxedOptions = [&](const std::vector<int>& folded, int rings, bool afterRounding) -> std::optional<ParameterizeOptions> {
    const int rounds = afterRounding ? options.rounding_relaxation_rounds : options.iso_relaxation_rounds;
    if (!options.align_features || rounds <= 0 || folded.empty()) return std::nullopt;
    // The work cap (max_factorizations): a restart costs about what this run has cost so far.
    if (2 * solves > options.max_factorizations) {
      result.workCapped = true;
      return std::nullopt;
    }
    std::vector<char> near(mesh.n_vertices(), 0);
    for (int t : folded)
      for (auto v : mesh.fv_range(Mesh::FaceHandle(t))) near[v.idx()] = 1;
    for (int ring = 0; ring < rings; ++ring) {
      std::vector<char> grown = near;
      for (auto vh : mesh.vertices())
        if (near[vh.idx()])
          for (auto w : mesh.vv_range(vh)) grown[w.idx()] = 1;
      near = std::move(grown);
    }
    ParameterizeOptions relaxed = options;
    relaxed.free_feature_edges.resize(nE, 0);
    int freed = 0;
    for (auto eh : mesh.edges()) {
      const int e = eh.idx();
      if (!geometry.feature[e] || geometry.boundary[e] || relaxed.free_feature_edges[e]) continue;
      auto hh = mesh.halfedge_handle(eh, 0);
      if (near[mesh.from_vertex_handle(hh).idx()] || near[mesh.to_vertex_handle(hh).idx()]) {
        relaxed.free_feature_edges[e] = 1;
        ++freed;
      }
    }
    if (freed == 0) return std::nullopt;
    (afterRounding ? relaxed.rounding_relaxation_rounds : relaxed.iso_relaxation_rounds) = rounds - 1;
    relaxed.max_factorizations = options.max_factorizations - solves;
    relaxed.quad_size = h;  // the same grid
    relaxed.target_quads.reset();
    return relaxed;
  };
  auto freedCount = [&](const ParameterizeOptions& o) {
    int n = 0;
    for (char c : o.free_feature_edges) n += c != 0;
    return n;
  };
  if (auto relaxed = relaxedOptions(foldedFaces(P * y), kRelaxRings, false)) {
    // The continuous map already folds next to a curve: no rounding will mend that.
    const double before = timer.seconds();
    ParameterizeResult again = parameterize(mesh, geometry, inputCut, *relaxed, progress);
    again.relaxedIsoLines = std::max(again.relaxedIsoLines, freedCount(*relaxed));
    again.seconds += before;
    result.solves = solves;
    result.backSolves = backSolves;
    addParameterizeWork(again, result);
    ++again.restarts;
    return again;
  }
  int folds = stiffen(options.stiffening_rounds, false);
  if (folds < 0) return failed("stiffening");

  // Rounding (MIQ's greedy order: singular vertices first, then the unknown closest to an
  // integer), fold-aware (in the spirit of Bommes et al. 2013, Sec. 4), in two kinds of steps:
  //  * a batch (see below): many open unknowns of the current class (singular / other) rounded at
  //    once with one factorization; members whose neighbourhood folds more are taken back.
  //  * a single rounding otherwise: fixing y_i = n moves the constrained minimizer by
  //    (n − y_i) w / w_i with w the constrained response to e_i, so neighbouring integers are
  //    evaluated exactly from one back-solve; the nearest is kept unless another folds fewer faces,
  //    and a kept rounding that adds folds is counted in foldingRoundings.
  Eigen::VectorXd xw = P * y;
  std::vector<char> open(nY, 0);
  for (int j : intY) open[j] = 1;
  int openCount = options.round_integers ? static_cast<int>(intY.size()) : 0;
  int rounded = 0, foldingRoundings = 0, trials = 0;
  const int refactorEvery = std::max(1, options.refactor_every);
  const int minBatch = options.min_batch > 0 ? std::max(2, options.min_batch) : std::numeric_limits<int>::max();
  Eigen::VectorXd e = Eigen::VectorXd::Zero(nY);
  // Trial responses K⁻¹e_i, trial_block at a time: one pass over the factor for the block
  // (SupernodalCholesky::solveMany, dense products) instead of one triangular solve pair each.
  // Valid until the next factorization (blockGeneration); a rounding whose variable is not in the
  // block (the order changed) starts a new one.
  const int trialBlock = std::max(1, options.trial_block);
  std::vector<int> blockColumn(trialBlock > 1 ? nY : 0, -1), blockVars;
  Eigen::MatrixXd blockResponses;
  int blockGeneration = -1;
  auto fracOf = [&](int j) { return std::abs(y[j] - std::round(y[j])); };
  // Batches (min_batch > 0): the footprint of a free integer y_j is the set of faces with a corner
  // whose uv depends on it (column j of P); its neighbourhood, the footprint grown by
  // batch_separation_rings face rings. Members of one batch have disjoint neighbourhoods.
  // singleOnly: taken back out of a batch (or a footprint too long to batch): rounded one at a time.
  std::vector<char> singleOnly(nY, 0);
  std::vector<std::vector<int>> footprint;
  std::vector<int> region;  // face → 1 when a disjoint batch member's neighbourhood holds it (−1: none)
  const std::size_t maxFootprint = static_cast<std::size_t>(std::max(1, options.batch_max_footprint));
  if (minBatch < std::numeric_limits<int>::max() && openCount > 0) {
    footprint.resize(nY);
    // The footprint, by what the integer is: a wedge's uv (a singular vertex's) moves the faces
    // around its vertex; a seam translation those along the cut edges whose translation depends
    // on it (its seam). (Not P's column: the elimination expresses whole seams in terms of one wedge.)
    std::vector<int> vertexOfWedge(wedges.count, -1);
    for (auto fh : mesh.faces()) {
      int c = 0;
      for (auto v : mesh.fv_range(fh)) vertexOfWedge[wedges.ofCorner[3 * fh.idx() + c++]] = v.idx();
    }
    auto addEdgeFaces = [&](int e, std::vector<int>& fp) {
      for (int k = 0; k < 2; ++k) {
        auto hh = mesh.halfedge_handle(Mesh::EdgeHandle(e), k);
        if (!mesh.is_boundary(hh)) fp.push_back(mesh.face_handle(hh).idx());
      }
    };
    for (int e = 0; e < nE; ++e) {
      if (!cut.cut[e]) continue;
      for (int k = 0; k < 2; ++k) {
        const int i = tvar(e, k);
        if (yOf[i] >= 0) {
          if (integer[i]) addEdgeFaces(e, footprint[yOf[i]]);
        } else {
          for (auto [j, c] : elim.expression(i))
            if (integer[j] && footprint[yOf[j]].size() <= 2 * maxFootprint) addEdgeFaces(e, footprint[yOf[j]]);
        }
      }
    }
    for (int j : intY) {
      std::vector<int>& fp = footprint[j];
      if (xOf[j] < nXw)
        for (auto f : mesh.vf_range(Mesh::VertexHandle(vertexOfWedge[xOf[j] / 2]))) fp.push_back(f.idx());
      std::sort(fp.begin(), fp.end());
      fp.erase(std::unique(fp.begin(), fp.end()), fp.end());
      if (fp.size() > maxFootprint || fp.empty()) singleOnly[j] = 1, fp.clear();
    }
    region.assign(nF, -1);
  }
  // Grows `faces` by batch_separation_rings face rings into the next member's neighbourhood. With
  // `disjoint`, it is refused (false) when it meets an earlier member's; else its faces are marked.
  std::vector<std::vector<int>> neighbourhood;  // per batch member
  std::vector<int> touchedRegion;
  std::vector<char> inGrown(footprint.empty() ? 0 : nF, 0);
  auto claimNeighbourhood = [&](const std::vector<int>& faces, bool disjoint) {
    std::vector<int> grown(faces.begin(), faces.end());
    for (int t : grown) inGrown[t] = 1;
    std::size_t ringStart = 0;
    for (int ring = 0; ring < options.batch_separation_rings; ++ring) {
      const std::size_t ringEnd = grown.size();
      for (std::size_t k = ringStart; k < ringEnd; ++k)
        for (auto ff : mesh.ff_range(Mesh::FaceHandle(grown[k])))
          if (!inGrown[ff.idx()]) inGrown[ff.idx()] = 1, grown.push_back(ff.idx());
      ringStart = ringEnd;
    }
    bool free = true;
    for (int t : grown) {
      inGrown[t] = 0;
      if (region[t] >= 0) free = false;
    }
    if (disjoint && !free) return false;
    if (disjoint)
      for (int t : grown) region[t] = 1, touchedRegion.push_back(t);
    neighbourhood.push_back(std::move(grown));
    return true;
  };
  while (openCount > 0) {
    bool singularLeft = false;
    for (int j : intY)
      if (open[j] && singularY[j]) singularLeft = true;
    // This class's open unknowns, closest to an integer first.
    std::vector<std::pair<double, int>> candidates;
    for (int j : intY)
      if (open[j] && (singularY[j] != 0) == singularLeft) candidates.push_back({fracOf(j), j});
    std::sort(candidates.begin(), candidates.end());
    // A batch: the candidates within batch_threshold of an integer, closest first (with
    // batch_overlap_seams off, only those whose neighbourhoods are disjoint from the members' taken
    // before: rounding one moves the minimizer by a response that decays away from its footprint).
    // Seam translations' footprints meet where the seams do, so by default neighbourhoods may
    // overlap and a new fold is blamed on every member whose neighbourhood holds it. All are rounded
    // to their nearest integer with one factorization; members in whose neighbourhood the map now
    // folds more faces than before are taken back (one more factorization) and rounded one at a time
    // later, fold-aware. A batch is formed only when at least min_batch members are found: below that
    // the single roundings' back-solves cost less than the factorizations.
    std::vector<int> batch;
    if (!footprint.empty()) {
      const bool disjoint = !options.batch_overlap_seams;
      for (auto [f, j] : candidates) {
        if (f > options.batch_threshold) break;
        if (singleOnly[j]) continue;
        if (claimNeighbourhood(footprint[j], disjoint)) batch.push_back(j);
      }
      for (int t : touchedRegion) region[t] = -1;
      touchedRegion.clear();
      if (static_cast<int>(batch.size()) < minBatch) {
        batch.clear();
        neighbourhood.clear();
      }
    }
    if (!batch.empty()) {
      std::vector<char> wasFolded(nF, 0), isFoldedNow(nF, 0);
      for (int t : foldedFaces(xw)) wasFolded[t] = 1;
      for (int j : batch) y[j] = std::round(y[j]), fixed[j] = 1;
      if (!solveFull()) return failed("rounding");
      ++result.batches;
      std::vector<int> foldedNow = foldedFaces(P * y);
      for (int t : foldedNow) isFoldedNow[t] = 1;
      std::vector<int> before(batch.size(), 0), after(batch.size(), 0);
      for (std::size_t m = 0; m < batch.size(); ++m)
        for (int t : neighbourhood[m]) before[m] += wasFolded[t], after[m] += isFoldedNow[t];
      neighbourhood.clear();
      int takenBack = 0;
      for (std::size_t m = 0; m < batch.size(); ++m) {
        const int j = batch[m];
        if (after[m] > before[m]) {
          fixed[j] = 0;
          singleOnly[j] = 1;
          ++takenBack;
        } else {
          open[j] = 0;
          --openCount;
          ++rounded;
          ++result.batchedRoundings;
        }
      }
      if (takenBack > 0) {
        ++result.rejectedBatches;
        result.batchTakenBack += takenBack;
        if (!solveFull()) return failed("rounding");
        foldedNow = foldedFaces(P * y);
      }
      folds = static_cast<int>(foldedNow.size());
      xw = P * y;
      if (reportProgress(progress, "parameterization", double(rounded) / intY.size(), "rounding")) {
        result.status = Status::cancelled();
        return result;
      }
      continue;
    }
    const int i = candidates.front().second;
    if (!factorIsCurrent) {  // the stiffening before rounding re-solved with a low-rank correction
      if (!ensureFactor()) return failed("rounding");
      xw = P * y;
    }
    open[i] = 0;
    --openCount;
    Timer tTrial;
    Eigen::VectorXd w;
    if (trialBlock == 1) {
      e[i] = 1;
      w = chol.solve(e);
      e[i] = 0;
      ++result.blockSolves;
    } else {
      if (blockGeneration != factorGeneration || blockColumn[i] < 0) {
        // A new block: i and the next open candidates of its class (closest to an integer first),
        // as many as the roundings left before the next factorization.
        for (int j : blockVars) blockColumn[j] = -1;
        blockVars.assign(1, i);
        const int room = std::min<int>(trialBlock, refactorEvery - static_cast<int>(pendingVar.size()));
        for (std::size_t k = 1; k < candidates.size() && static_cast<int>(blockVars.size()) < room; ++k)
          blockVars.push_back(candidates[k].second);
        Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nY, static_cast<Eigen::Index>(blockVars.size()));
        for (std::size_t c = 0; c < blockVars.size(); ++c) E(blockVars[c], c) = 1, blockColumn[blockVars[c]] = static_cast<int>(c);
        blockResponses = chol.solveMany(E);
        blockGeneration = factorGeneration;
        ++result.blockSolves;
      }
      w = blockResponses.col(blockColumn[i]);
    }
    ++backSolves;
    for (std::size_t q = 0; q < pendingVar.size(); ++q) w -= pendingW[q] * (pendingW[q][i] / pendingD[q]);
    for (int q : pendingVar) w[q] = 0;  // exactly (it is 0 up to rounding): fixed values must not drift
    double wi = w[i];
    if (!(std::abs(wi) > 1e-300) || !std::isfinite(wi)) {
      // Already determined by the fixed unknowns (cannot happen for a free unknown of an SPD
      // system; guarded so a breakdown is reported, not divided by).
      continue;
    }
    const double v = y[i], n0 = std::round(v), n1 = v >= n0 ? n0 + 1 : n0 - 1;
    double n = n0;
    if (trials < options.max_fold_aware_solves) {
      ++trials;
      Eigen::VectorXd dx = P * (w / wi);
      auto foldsAt = [&](double target) {
        Timer tFold;
        int count = 0;
        Eigen::VectorXd trial = xw + (target - v) * dx;
        for (int t = 0; t < nF; ++t) count += isFolded(trial, t);
        ++result.foldChecks;
        result.foldCheckSeconds += tFold.seconds();
        return count;
      };
      // Nearest first; if it adds folds, the other neighbour, then the next integers out to
      // kMaxRoundingReach (a stiff unknown — small w_i — that collapses faces at both neighbours
      // is often one whose constraints tie it to others with coefficient 2, e.g. a box side that
      // must be even; the fold-free integer is then two steps away).
      int f0 = foldsAt(n0);
      const double dir = n1 > n0 ? 1 : -1;
      for (int reach = 1; f0 > folds && reach <= 2 * kMaxRoundingReach; ++reach) {
        double cand = n0 + dir * ((reach + 1) / 2) * (reach % 2 ? 1 : -1);
        int fc = foldsAt(cand);
        if (fc < f0) n = cand, f0 = fc;
      }
      if (f0 > folds) ++foldingRoundings;
      folds = f0;
    }
    result.trialSeconds += tTrial.seconds();
    y += (n - v) / wi * w;
    y[i] = n;
    fixed[i] = 1;
    ++rounded;
    pendingVar.push_back(i);
    pendingD.push_back(wi);
    pendingW.push_back(std::move(w));
    if (static_cast<int>(pendingVar.size()) >= refactorEvery) {
      // The factorization is renewed anyway: stiffen the faces folded so far first (Bommes et al.
      // 2009, Sec. 5, applied during rounding rather than only after it), so later roundings see
      // a map that resists folding where it already folds.
      if (options.stiffen_while_rounding && folds > 0) {
        std::vector<int> folded = foldedFaces(P * y);
        for (int t : folded) {
          stiffness[t] = std::min(stiffness[t] * kStiffenFactor, kMaxStiffness);
          for (auto ff : mesh.ff_range(Mesh::FaceHandle(t)))
            stiffness[ff.idx()] = std::min(stiffness[ff.idx()] * kStiffenFactor, kMaxStiffness);
        }
        assemble();
      }
      if (!solveFull()) return failed("rounding");
      folds = static_cast<int>(foldedFaces(P * y).size());
    }
    xw = P * y;
    if (reportProgress(progress, "parameterization", double(rounded) / intY.size(), "rounding")) {
      result.status = Status::cancelled();
      return result;
    }
  }
  // The low-rank updates leave y the constrained minimizer of the last factorization's system with
  // every rounding fixed, up to their accumulated rounding errors (cond(K)·ε·|uv|, up to ~1e-5 of a
  // cell on a small mesh: enough to move a vertex that sits on an iso-line of an exact grid across
  // it). A fresh solve removes those; when the map folds, the stiffening below starts with one (and
  // undoes a round from a kept y only once it is such a solve's), so this one is skipped then
  // (resolve_after_rounding: always, as before).
  const bool foldsAfterRounding = folds > 0 || !foldedFaces(P * y).empty();
  const bool stiffenAfterRounding = foldsAfterRounding && options.stiffening_rounds > 0;
  if ((options.resolve_after_rounding || !stiffenAfterRounding) && !solveFull()) return failed("after rounding");
  if (stiffenAfterRounding)
    if (stiffen(options.stiffening_rounds, true) < 0) return failed("stiffening after rounding");
  result.foldingRoundings = foldingRoundings;
  result.solves = solves;
  result.backSolves = backSolves;
  result.integerVariables = rounded;
  int unroundable = 0;
  for (int i = 0; i < nX; ++i) {
    if (!integer[i]) continue;
    double v = xValue(i, y), r = std::abs(v - std::round(v));
    result.maxIntegerResidual = std::max(result.maxIntegerResidual, r);
    if (r > kIntegral) ++unroundable;
  }
  result.unroundable = unroundable;

  SeamlessMap& map = result.map;
  xw = P * y;
  map.uv.resize(nF);
  map.rotation.assign(nE, 0);
  map.translation.assign(nE, Vec2::Zero());
  map.cut = cut.cut;
  for (int t = 0; t < nF; ++t)
    for (int c = 0; c < 3; ++c) map.uv[t][c] = Vec2(xw[uvar(t, c, 0)], xw[uvar(t, c, 1)]);
  for (int ee = 0; ee < nE; ++ee)
    if (cut.cut[ee]) {
      map.rotation[ee] = cut.rotation[ee];
      map.translation[ee] = Vec2(std::round(xValue(tvar(ee, 0), y)), std::round(xValue(tvar(ee, 1), y)));
    }
  map.flippedFaces = foldedFaces(xw);
  double energy = 0;
  for (int t = 0; t < nF; ++t) {
    const auto& p = geometry.cornerUV[t];
    const auto& u = map.uv[t];
    Mat2 X, U;
    X << (p[1] - p[0]).x(), (p[2] - p[0]).x(), (p[1] - p[0]).y(), (p[2] - p[0]).y();
    U << (u[1] - u[0]).x(), (u[2] - u[0]).x(), (u[1] - u[0]).y(), (u[2] - u[0]).y();
    Mat2 J = U * X.inverse();
    energy += geometry.area[t] * (J - cut.frame[t].inverse() / h).squaredNorm();
  }
  result.energy = energy / std::max(geometry.totalArea, 1e-300) * h * h;
  result.relaxedIsoLines = freedCount(options);
  result.seconds = timer.seconds();
  if (auto relaxed = relaxedOptions(map.flippedFaces, kRelaxRingsAfterRounding, true)) {
    // Rounding folded faces next to a curve: free the curve there and round again; kept only if
    // it folds fewer faces.
    ParameterizeResult again = parameterize(mesh, geometry, inputCut, *relaxed, progress);
    if (!again.status.ok()) return again;
    again.relaxedIsoLines = std::max(again.relaxedIsoLines, freedCount(*relaxed));
    again.seconds += result.seconds;
    if (again.map.flippedFaces.size() < result.map.flippedFaces.size()) {
      addParameterizeWork(again, result);
      ++again.restarts;
      return again;
    }
    result.seconds = again.seconds;
    addParameterizeWork(result, again);
    ++result.restarts;
  }
  return result;
}

void addParameterizeWork(ParameterizeResult& into, const ParameterizeResult& from) {
  into.solves += from.solves;
  into.backSolves += from.backSolves;
  into.blockSolves += from.blockSolves;
  into.batches += from.batches;
  into.rejectedBatches += from.rejectedBatches;
  into.batchTakenBack += from.batchTakenBack;
  into.batchedRoundings += from.batchedRoundings;
  into.analyses += from.analyses;
  into.stiffeningSolves += from.stiffeningSolves;
  into.restarts += from.restarts;
  into.foldChecks += from.foldChecks;
  into.factorizeSeconds += from.factorizeSeconds;
  into.trialSeconds += from.trialSeconds;
  into.assembleSeconds += from.assembleSeconds;
  into.eliminateSeconds += from.eliminateSeconds;
  into.analyzeSeconds += from.analyzeSeconds;
  into.foldCheckSeconds += from.foldCheckSeconds;
  into.lowRankSolves += from.lowRankSolves;
  into.lowRankColumns += from.lowRankColumns;
  into.lowRankSeconds += from.lowRankSeconds;
  into.lowRankResidual = std::max(into.lowRankResidual, from.lowRankResidual);
  into.workCapped = into.workCapped || from.workCapped;
}

}  // namespace mf
