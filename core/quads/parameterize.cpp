#include "core/quads/parameterize.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/common/timer.h"

namespace mf {

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

constexpr double kStiffenFactor = 4;    // stiffness multiplier per stiffening round on folded faces and their neighbours
constexpr double kMaxStiffness = 256;   // cap: beyond it the energy's conditioning suffers more than the folds gain
constexpr double kMaxPenaltyBoost = 16; // the penalty weight follows the stiffness up to this factor (see solve)

// A hard linear constraint Σ coef·x[index] = rhs.
struct Constraint {
  std::vector<std::pair<int, double>> terms;
  double rhs = 0;
};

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

}  // namespace

ParameterizeResult parameterize(const Mesh& mesh, const Geometry& geometry, const CutGraph& cut,
                                const ParameterizeOptions& options, const ProgressCallback& progress) {
  Timer timer;
  ParameterizeResult result;
  const int nF = static_cast<int>(mesh.n_faces()), nE = static_cast<int>(mesh.n_edges());

  // Grid spacing h: uv = F⁻¹ x / h, so #quads ≈ Σ_t |t| / (h² |det F_t|).
  double paramArea = 0;
  for (int t = 0; t < nF; ++t) paramArea += geometry.area[t] / std::abs(cut.frame[t].determinant());
  double h;
  if (options.quad_size) {
    h = *options.quad_size;
  } else {
    long target = options.target_quads ? *options.target_quads
                                       : std::max<long>(1, nF / std::max<long>(1, options.default_faces_per_quad));
    h = std::sqrt(paramArea / static_cast<double>(target));
  }
  if (!(h > 0) || !std::isfinite(h)) {
    result.status = Status::invalid("quad density gives a non-positive grid spacing");
    return result;
  }
  result.gridSpacing = h;

  Wedges wedges = buildWedges(mesh, cut.cut);
  for (int w : wedges.ofCorner)
    if (w < 0) {
      result.status = Status::internal("a face corner belongs to no wedge (non-manifold vertex?)");
      return result;
    }
  const int nX = 2 * wedges.count;
  auto uvar = [&](int face, int corner, int k) { return 2 * wedges.ofCorner[3 * face + corner] + k; };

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
  std::vector<Triplet> hTrip;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nX);
  auto assembleEnergy = [&]() {
    hTrip.clear();
    rhs.setZero();
    for (int t = 0; t < nF; ++t) {
      const auto& grad = grads[t];
      Mat2 target = cut.frame[t].inverse() / h;
      double w = geometry.area[t] * stiffness[t];
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          for (int c = 0; c < 3; ++c) {  // residual = Σ_c grad[c][b] · u_c[a] − target(a, b)
            int i = uvar(t, c, a);
            rhs[i] += w * grad[c][b] * target(a, b);
            for (int d = 0; d < 3; ++d) hTrip.emplace_back(i, uvar(t, d, a), w * grad[c][b] * grad[d][b]);
          }
    }
  };
  assembleEnergy();
  // The uv area a face should have, |t| / (h² |det F_t|); a face whose uv area falls below
  // kMinAreaRatio of it is degenerate (collapsed onto a line or a point) and counts as a fold.
  std::vector<double> targetArea(nF);
  for (int t = 0; t < nF; ++t) targetArea[t] = geometry.area[t] / (h * h * std::abs(cut.frame[t].determinant()));
  constexpr double kMinAreaRatio = 1e-3;

  // Hard constraints (seams, iso-lines, gauge, rounded values) and the linear forms that must
  // become integers. A seam is written translation-free, (u1_B − u1_A) = R (u0_B − u0_A); its
  // translation t_e = u1_A − R u0_A is one of the integer forms.
  std::vector<Constraint> hard, integerForms, firstForms;
  auto seamForm = [&](int wa1, int wa0, const Mat2& R, int k, double sign, Constraint& c) {
    c.terms.push_back({2 * wa1 + k, sign});
    for (int j = 0; j < 2; ++j)
      if (R(k, j) != 0) c.terms.push_back({2 * wa0 + j, -sign * R(k, j)});
  };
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
    for (int k = 0; k < 2; ++k) {
      Constraint c;
      seamForm(wB1, wB0, R, k, 1.0, c);
      seamForm(wA1, wA0, R, k, -1.0, c);
      hard.push_back(c);
      Constraint t;
      seamForm(wA1, wA0, R, k, 1.0, t);
      integerForms.push_back(t);
    }
  }
  for (auto vh : mesh.vertices()) {
    if (cut.singularity[vh.idx()] == 0) continue;
    for (auto oh : mesh.voh_range(vh)) {
      if (mesh.is_boundary(oh)) continue;
      int f = mesh.face_handle(oh).idx(), c = cornerOf(mesh, oh);
      for (int k = 0; k < 2; ++k) firstForms.push_back(Constraint{{{uvar(f, c, k), 1.0}}, 0});
      break;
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
        continue;
      }
      for (auto [f, k] : ie.faceK)
        if (f >= 0) held[f][k] = 1;
      hard.push_back(Constraint{{{uvar(ie.f, ie.ca, ie.k), 1.0}, {uvar(ie.f, ie.cb, ie.k), -1.0}}, 0});
      integerForms.push_back(Constraint{{{uvar(ie.f, ie.ca, ie.k), 1.0}}, 0});
    }
  }
  // Gauge: the map is defined up to a translation per connected component. A weak spring on one
  // wedge of each (not a hard pin, which would fight the integer conditions once they fix the
  // translation) keeps the system definite; its pull is 1e-8 of the energy's stiffness.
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
        for (auto ff : mesh.ff_range(Mesh::FaceHandle(t)))
          if (component[ff.idx()] < 0) component[ff.idx()] = seed, stack.push_back(ff.idx());
      }
      for (int k = 0; k < 2; ++k) gaugeVars.push_back(uvar(seed, 0, k));
    }
  }

  // Constrained least squares by the augmented Lagrangian: one SPD factorization of
  // M = H + w CᵀC per solve, multiplier updates (warm-started from the previous solve) until the
  // constraints hold to rounding. M's sparsity pattern is that of H plus every constraint that may
  // ever be imposed (the integer forms enter with weight 0 until rounded), so the symbolic analysis
  // (fill-reducing ordering) is done once and every later solve is a numeric factorization only.
  double meanDiag = 0;
  {
    Eigen::VectorXd diag = Eigen::VectorXd::Zero(nX);
    for (const Triplet& tr : hTrip)
      if (tr.row() == tr.col()) diag[tr.row()] += tr.value();
    meanDiag = nX > 0 ? diag.sum() / nX : 1;
  }
  if (!(meanDiag > 0) || !std::isfinite(meanDiag)) {
    result.status = Status::invalid("parameterization energy is degenerate (zero-area faces?)");
    return result;
  }
  // Penalty weight of the augmented Lagrangian: 1e4 above the energy's mean diagonal, so the
  // multiplier iteration contracts by ~1e-4 per step.
  double w = 1e4 * meanDiag;
  std::vector<Constraint> candidates = firstForms;
  const std::size_t nFirst = firstForms.size();
  candidates.insert(candidates.end(), integerForms.begin(), integerForms.end());

  std::vector<Triplet> patternTrip;  // weight-0 entries: every candidate's CᵀC pattern
  for (const Constraint& c : candidates)
    for (auto [i, a] : c.terms)
      for (auto [j, b] : c.terms) patternTrip.emplace_back(i, j, 0.0);
  Eigen::SimplicialLDLT<SpMat> ldlt;
  bool analyzed = false;
  Eigen::VectorXd lambda;  // multipliers of `hard`, in order (new rows start at 0)

  Eigen::VectorXd x = Eigen::VectorXd::Zero(nX);
  auto evaluate = [&](const Constraint& c) {
    double v = 0;
    for (auto [i, coef] : c.terms) v += coef * x[i];
    return v;
  };
  int solves = 0;
  // Returns the largest constraint violation (infinity when the system could not be solved).
  // A violation that does not vanish means the constraints are inconsistent.
  auto solve = [&]() -> double {
    ++solves;
    const int nC = static_cast<int>(hard.size());
    std::vector<Triplet> ct, mt = hTrip;
    mt.insert(mt.end(), patternTrip.begin(), patternTrip.end());
    for (int i : gaugeVars) mt.emplace_back(i, i, 1e-8 * meanDiag);
    Eigen::VectorXd d(nC);
    for (int r = 0; r < nC; ++r) {
      for (auto [i, coef] : hard[r].terms) {
        ct.emplace_back(r, i, coef);
        for (auto [j, b] : hard[r].terms) mt.emplace_back(i, j, w * coef * b);
      }
      d[r] = hard[r].rhs;
    }
    SpMat C(nC, nX), M(nX, nX);
    C.setFromTriplets(ct.begin(), ct.end());
    M.setFromTriplets(mt.begin(), mt.end());
    if (!analyzed) ldlt.analyzePattern(M), analyzed = true;
    ldlt.factorize(M);
    if (ldlt.info() != Eigen::Success) return 1e300;
    Eigen::VectorXd old = lambda;
    lambda = Eigen::VectorXd::Zero(nC);
    lambda.head(std::min<Eigen::Index>(nC, old.size())) = old.head(std::min<Eigen::Index>(nC, old.size()));
    double violation = 1e300;
    for (int it = 0; it < 40; ++it) {
      Eigen::VectorXd xi = ldlt.solve(rhs + C.transpose() * (w * d - lambda));
      if (!xi.allFinite()) return 1e300;
      x = xi;
      Eigen::VectorXd r = C * x - d;
      lambda += w * r;
      double v = r.size() ? r.lpNorm<Eigen::Infinity>() : 0.0;
      if (v > 0.5 * violation && v > 1e-9) {  // stalled: inconsistent constraints
        violation = v;
        break;
      }
      violation = v;
      if (v < 1e-11) break;
    }
    return violation;
  };
  constexpr double kFeasible = 1e-7;  // violation (uv units) below which the constraints hold

  // Folded or degenerate faces of the current map: uv area <= kMinAreaRatio · target (the corner
  // positions cornerUV are CCW in B̄_t, so sign det J = sign of the uv triangle's area).
  auto foldedFaces = [&](const Eigen::VectorXd& y) {
    std::vector<int> out;
    for (int t = 0; t < nF; ++t) {
      Vec2 u0(y[uvar(t, 0, 0)], y[uvar(t, 0, 1)]), u1(y[uvar(t, 1, 0)], y[uvar(t, 1, 1)]),
          u2(y[uvar(t, 2, 0)], y[uvar(t, 2, 1)]);
      Vec2 a = u1 - u0, b = u2 - u0;
      if (!(0.5 * (a.x() * b.y() - a.y() * b.x()) > kMinAreaRatio * targetArea[t])) out.push_back(t);
    }
    return out;
  };
  // Stiffening (Bommes et al. 2009, Sec. 5): raise the weight of folded faces and their neighbours
  // and re-solve, until no face is folded or `rounds` re-solves are spent. The constraints (and the
  // integers already rounded) stay; only the distortion moves to where it does no harm.
  auto stiffen = [&](int rounds) {
    std::vector<int> folded = foldedFaces(x);
    for (int round = 0; round < rounds && !folded.empty(); ++round) {
      std::vector<char> bump(nF, 0);
      for (int t : folded) {
        bump[t] = 1;
        for (auto ff : mesh.ff_range(Mesh::FaceHandle(t))) bump[ff.idx()] = 1;
      }
      double maxStiffness = 1;
      for (int t = 0; t < nF; ++t) {
        if (bump[t]) stiffness[t] = std::min(stiffness[t] * kStiffenFactor, kMaxStiffness);
        maxStiffness = std::max(maxStiffness, stiffness[t]);
      }
      // The multiplier iteration contracts by ~stiffness·meanDiag / w per step: raise w with the
      // stiffness, but only so far (kMaxPenaltyBoost) that M's condition number (~w / meanDiag)
      // keeps the solution's rounding error (~cond · 1e-16 · |uv|) far below kFeasible.
      w = 1e4 * meanDiag * std::min(maxStiffness, kMaxPenaltyBoost);
      assembleEnergy();
      Eigen::VectorXd before = x;
      if (solve() > kFeasible) {
        x = before;
        break;
      }
      folded = foldedFaces(x);
    }
    return static_cast<int>(folded.size());
  };

  if (reportProgress(progress, "parameterization", 0.0, "continuous solve")) {
    result.status = Status::cancelled();
    return result;
  }
  if (solve() > kFeasible) {
    result.status = Status::internal("parameterization constraints are inconsistent before rounding");
    return result;
  }
  result.foldsBeforeRounding = static_cast<int>(foldedFaces(x).size());
  int folds = stiffen(options.stiffening_rounds);

  // Greedy rounding (MIQ) that refuses fold-overs (in the spirit of Bommes et al. 2013, Sec. 4: an
  // integer-grid map is only valid without folds, and naive rounding is what creates them):
  // singular vertices first, then the forms closest to an integer, in batches. A batch is accepted
  // when the constraints stay consistent and no new face folds; otherwise it is halved. A single
  // form that would fold faces is tried at its other neighbouring integer; when both fold, the one
  // folding fewer faces is kept (the map must be integral) and counted in foldingRoundings.
  // A form whose integer the constraints cannot meet at all is left continuous and reported.
  std::vector<char> done(candidates.size(), 0);
  int rounded = 0, unroundable = 0, foldingRoundings = 0;
  const std::size_t maxBatch = std::max<std::size_t>(1, candidates.size() / std::max(1, options.rounding_batches));
  std::size_t batch = maxBatch;
  Eigen::VectorXd accepted = x, acceptedLambda = lambda;
  auto revert = [&](std::size_t before) {
    hard.resize(before);
    x = accepted;
    lambda = acceptedLambda;
  };
  auto accept = [&]() {
    accepted = x;
    acceptedLambda = lambda;
  };
  while (true) {
    std::vector<int> open;
    std::vector<double> frac(candidates.size(), 0);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (done[i]) continue;
      double v = evaluate(candidates[i]);
      frac[i] = std::abs(v - std::round(v));
      if (frac[i] < 1e-9) { done[i] = 1; continue; }  // already integral (implied by earlier roundings)
      open.push_back(static_cast<int>(i));
    }
    if (open.empty()) break;
    std::stable_sort(open.begin(), open.end(), [&](int a, int b) {
      bool fa = static_cast<std::size_t>(a) < nFirst, fb = static_cast<std::size_t>(b) < nFirst;
      return fa != fb ? fa : frac[a] < frac[b];
    });
    std::size_t take = std::min(batch, open.size());
    std::size_t before = hard.size();
    for (std::size_t k = 0; k < take; ++k) {
      Constraint c = candidates[open[k]];
      c.rhs = std::round(evaluate(c));
      hard.push_back(c);
    }
    bool feasible = solve() <= kFeasible;
    // Past the solve budget, folds no longer veto a rounding (plain greedy MIQ from there on).
    const bool foldAware = solves <= options.max_fold_aware_solves;
    int newFolds = feasible ? static_cast<int>(foldedFaces(x).size()) : 0;
    if (feasible && (newFolds <= folds || !foldAware)) {
      for (std::size_t k = 0; k < take; ++k) done[open[k]] = 1;
      rounded += static_cast<int>(take);
      if (newFolds > folds) foldingRoundings += static_cast<int>(take);
      folds = newFolds;
      accept();
      batch = std::min(batch * 2, maxBatch);
    } else if (take > 1) {
      revert(before);
      batch = std::max<std::size_t>(1, take / 2);
    } else if (!feasible) {
      revert(before);
      done[open[0]] = 1;
      ++unroundable;
    } else {
      // One form, consistent but folding: try the integer on its other side.
      Eigen::VectorXd firstX = x, firstLambda = lambda;
      const double n = hard.back().rhs;
      revert(before);
      const double v0 = evaluate(candidates[open[0]]);  // its continuous value (x = accepted again)
      Constraint c = candidates[open[0]];
      c.rhs = n + (v0 >= n ? 1.0 : -1.0);
      hard.push_back(c);
      bool feasible2 = solve() <= kFeasible;
      int folds2 = feasible2 ? static_cast<int>(foldedFaces(x).size()) : nF + 1;
      if (folds2 > newFolds) {  // keep the first choice
        hard.back().rhs = n;
        x = firstX;
        lambda = firstLambda;
        folds2 = newFolds;
      }
      if (folds2 > folds) ++foldingRoundings;
      folds = folds2;
      done[open[0]] = 1;
      ++rounded;
      accept();
    }
    if (reportProgress(progress, "parameterization", 1.0 - double(open.size()) / candidates.size(), "rounding")) {
      result.status = Status::cancelled();
      return result;
    }
  }
  if (solve() > kFeasible) {
    result.status = Status::internal("parameterization constraints became inconsistent after rounding");
    return result;
  }
  if (folds > 0) folds = stiffen(options.stiffening_rounds);
  result.foldingRoundings = foldingRoundings;
  result.solves = solves;
  for (const Constraint& c : candidates) {
    double v = evaluate(c);
    result.maxIntegerResidual = std::max(result.maxIntegerResidual, std::abs(v - std::round(v)));
  }
  result.unroundable = unroundable;
  result.integerVariables = rounded;

  SeamlessMap& map = result.map;
  map.uv.resize(nF);
  map.rotation.assign(nE, 0);
  map.translation.assign(nE, Vec2::Zero());
  map.cut = cut.cut;
  for (int t = 0; t < nF; ++t)
    for (int c = 0; c < 3; ++c) map.uv[t][c] = Vec2(x[uvar(t, c, 0)], x[uvar(t, c, 1)]);
  for (int e = 0; e < nE; ++e)
    if (cut.cut[e]) {
      auto h0 = mesh.halfedge_handle(Mesh::EdgeHandle(e), 0), h1 = mesh.halfedge_handle(Mesh::EdgeHandle(e), 1);
      int f0 = mesh.face_handle(h0).idx(), f1 = mesh.face_handle(h1).idx();
      Vec2 u0 = map.uv[f0][cornerOf(mesh, h0)], u1 = map.uv[f1][cornerOf(mesh, mesh.next_halfedge_handle(h1))];
      Vec2 t = u1 - rotateQuarter(u0, cut.rotation[e]);
      map.rotation[e] = cut.rotation[e];
      map.translation[e] = Vec2(std::round(t.x()), std::round(t.y()));
    }
  map.flippedFaces = foldedFaces(x);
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
  result.seconds = timer.seconds();
  return result;
}

}  // namespace mf
