// optimizeMetric: Gauss–Newton / Levenberg–Marquardt in log space (paper Sec. 3.3); see the header
// for the energy.
#include "core/metric/optimize_metric.h"
#include "core/common/half_worker.h"
#include "core/common/threads.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/IterativeLinearSolvers>
#include <complex>
#include <ctime>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <new>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#if MF_HAS_THREADS
#include <thread>
#endif

#include "core/common/timer.h"
#include "core/linalg/supernodal_cholesky.h"
#include "core/metric/sym2.h"

namespace mf {
namespace {

// Process CPU time, for the profile fields of MetricResult (the stage is single-threaded, so this is
// the stage's own work, unlike wall time on a shared machine).
class CpuTimer {
 public:
  CpuTimer() : start_(std::clock()) {}
  double seconds() const { return double(std::clock() - start_) / CLOCKS_PER_SEC; }

 private:
  std::clock_t start_;
};

using SpMat = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;
using VecX = Eigen::VectorXd;
using Vec3d = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Inexact Newton steps (a factorization of the projected Newton matrix, possibly of an earlier
// iteration, preconditions CG on Newton's matrix): relative residual of the step's linear system, and
// the CG iterations allowed before refactorizing. A relative residual of 1e-3 keeps the Newton-like
// local rate (forcing term η_k = 1e-3, Dembo–Eisenstat–Steihaug). The cap is about half a
// factorization's worth of CG iterations: on fandisk's 43k unknowns one supernodal factorization
// costs 0.19–0.35 s and one CG iteration (two triangular solves and a product) 11–13 ms, so a longer
// CG would cost more than the fresh factorization it avoids (measured on fandisk, features + sizing:
// cap 6 → 22 factorizations + 225 CG iterations, 8.4 s CPU; 12 → 19 + 383, 10.8 s; 24 → 15 + 657,
// 12.4 s). Fixed (not timed) so results are reproducible.
constexpr double kInexactTol = 1e-3;
// kFrozenCgIterations (the header) is that cap.
// An accepted full projected step (Hproj's model: each term's negative curvature clipped, so the
// model is stiffer than the energy along the clipped directions and the step too short) is tried at
// 2, 4, 8 times its length while E keeps falling; monotone, a few line energies each. Where Eq. 7's
// single-length P saturates (metric too short along d by > 1.6×: P² is concave there) every late
// step was such a step and the energy fell linearly by a factor 0.87 per iteration: fandisk, features
// + sizing, 50 iterations not converged (8.0 s CPU) → 16, converged (3.7 s), final energy 0.00168050
// → 0.00168044 (lower), S_δ 25.46 → 25.45 %. Only for designs with single lengths (the saturation
// it answers): on Fig. 8's design (scales + feature curves, no lengths) it slowed the creep instead,
// 41 iterations converged at 0.00148412 → 50 not converged at 0.00148432.
constexpr int kProjectedExtrapolations = 3;
// kFrozenProbeInterval: see the header.
// Energy at which the residuals are at rounding level of the log-metric (|r| ~ 1e-14): stop.
constexpr double kEnergyFloor = 1e-28;
// Step of the central differences of the analytic residual gradients giving r ∇²r of the nonlinear
// terms (Newton's part of the Hessian beyond JᵀJ): truncation O(h²) ≈ 1e-8 relative for the O(1)
// third derivatives of ln uᵀe^𝔤u, rounding O(ε/h) ≈ 1e-12; it only shapes the step (the gradient and
// the energy stay analytic, and the line search keeps E monotone).
constexpr double kHessianStep = 1e-4;
// Unknowns per face: (m, p, q) of 𝔤 = m I + [[p, q], [q, −p]] (sym2.h). Transport leaves m alone and
// rotates (p, q), so in these coordinates the linear terms never couple the trace with the
// anisotropy: the normal equations of a linear design split into two independent blocks, which the
// fill-reducing ordering sees (a third of the factorization cost of the coupled (a, b, c) form).
Vec3d toMpq(const Mat2& S) { return {0.5 * (S(0, 0) + S(1, 1)), 0.5 * (S(0, 0) - S(1, 1)), 0.5 * (S(0, 1) + S(1, 0))}; }
Mat2 fromMpq(const Vec3d& y) { return sym2::fromAbc(y[0] + y[1], y[2], y[0] - y[1]); }
// ∂/∂(m, p, q) from ∂/∂(a, b, c): a = m + p, b = q, c = m − p.
Vec3d gradToMpq(const Vec3d& g) { return {g[0] + g[2], g[0] - g[2], g[1]}; }


// (m, p, q) of R(φ)ᵀ 𝔤 R(φ) as a linear map of (m, p, q) of 𝔤: identity on m, a rotation of (p, q)
// by −2φ. Built from the definition; the m–(p, q) couplings are exactly zero and set so.
Mat3 transportMatrix(double phi) {
  const Mat2 R = rotation(phi);
  Mat3 T;
  for (int k = 0; k < 3; ++k) {
    Vec3d e = Vec3d::Zero();
    e[k] = 1;
    T.col(k) = toMpq(R.transpose() * fromMpq(e) * R);
  }
  T(0, 0) = 1;
  T(0, 1) = T(0, 2) = T(1, 0) = T(2, 0) = 0;
  return T;
}

Mat2 faceLog(const VecX& x, int t) { return fromMpq(x.segment<3>(3 * t)); }

enum Group { kSmooth = 0, kScale = 1, kDirection = 2, kCurve = 3, kGauge = 4, kGroups = 5 };

using Complex = std::complex<double>;
using SpMatC = Eigen::SparseMatrix<Complex>;
using VecXC = Eigen::VectorXcd;
using SpMatR = Eigen::SparseMatrix<double, Eigen::RowMajor>;
using SpMatRC = Eigen::SparseMatrix<Complex, Eigen::RowMajor>;

// Phase of the transport on z = p + iq: the (p, q) block of transportMatrix is the rotation
// [[cos, −sin], [sin, cos]], i.e. multiplication by cos + i sin.
Complex transportPhase(const Mat3& T) { return {T(1, 1), T(2, 1)}; }

// The linear residuals, one per tensor residual Σ_j c_j T_j 𝔤_j − 𝔤̂ (smoothness, scales, doubles,
// gauge), split exactly into their trace part (real rows of A_m over m) and their anisotropic part
// (complex rows of A_z over z = p + iq, with the transport phases): ‖𝔤‖²_F = 2m² + 2|z|², so
// r_F² = |A_m m − b_m|² + |A_z z − b_z|² with the √2 of the Frobenius norm folded into the rows.
struct LinearPart {
  // A_m and A_z share their pattern: compressed rows (outer, col) with the two value arrays.
  std::vector<int> outer{0}, col;
  std::vector<double> vm;
  std::vector<Complex> vz;
  std::vector<double> bm;
  std::vector<Complex> bz;
  std::vector<int> group;
  int rows = 0;
  // Adds the row w√2 [Σ_k coef_k · phase_k 𝔤_{face_k} − target].
  void addRow(int n, const int* face, const double* coef, const Complex* phase, double w, const Vec3d& target, int g) {
    const double s = w * std::sqrt(2.0);
    for (int k = 0; k < n; ++k) {
      if (coef[k] == 0) continue;
      col.push_back(face[k]);
      vm.push_back(s * coef[k]);
      vz.push_back(s * coef[k] * phase[k]);
    }
    outer.push_back(static_cast<int>(col.size()));
    bm.push_back(s * target[0]);
    bz.emplace_back(s * target[1], s * target[2]);
    group.push_back(g);
    ++rows;
  }
  void addDiagonal(int face, double w, const Vec3d& target, int g) {
    const double one = 1;
    const Complex ph = 1;
    addRow(1, &face, &one, &ph, w, target, g);
  }
};

// H_m = A_mᵀA_m and H_z = A_zᴴA_z on their common pattern, column by column (Gustavson: a dense
// accumulator over the rows holding column j), each column sorted.
void normalMatrices(const LinearPart& L, int nF, SpMat& Hm, SpMatC& Hz) {
  std::vector<int> cStart(nF + 1, 0);
  for (int c : L.col) ++cStart[c + 1];
  for (int j = 0; j < nF; ++j) cStart[j + 1] += cStart[j];
  std::vector<int> cRow(L.col.size()), cPos(L.col.size()), fill(cStart.begin(), cStart.end() - 1);
  for (int r = 0; r < L.rows; ++r)
    for (int q = L.outer[r]; q < L.outer[r + 1]; ++q) {
      const int k = fill[L.col[q]]++;
      cRow[k] = r;
      cPos[k] = q;
    }
  // Columns [j0, j1) into their own arrays (count[j − j0]: entries of column j); natively the two
  // halves of the columns run on two threads (each column's sums are the same on either).
  struct Part {
    std::vector<int> count, inner;
    std::vector<double> valM;
    std::vector<Complex> valZ;
  };
  auto columns = [&](int j0, int j1, Part& out) {
    std::vector<int> mark(nF, -1), list;
    std::vector<double> accM(nF, 0);
    std::vector<Complex> accZ(nF, 0);
    out.count.assign(j1 - j0, 0);
    out.inner.reserve(8 * static_cast<size_t>(j1 - j0));
    out.valM.reserve(out.inner.capacity());
    out.valZ.reserve(out.inner.capacity());
    for (int j = j0; j < j1; ++j) {
      list.clear();
      for (int k = cStart[j]; k < cStart[j + 1]; ++k) {
        const int r = cRow[k], pj = cPos[k];
        const double am = L.vm[pj];
        const Complex az = L.vz[pj];
        for (int q = L.outer[r]; q < L.outer[r + 1]; ++q) {
          const int i = L.col[q];
          if (mark[i] != j) {
            mark[i] = j;
            list.push_back(i);
            accM[i] = 0;
            accZ[i] = 0;
          }
          accM[i] += L.vm[q] * am;
          accZ[i] += std::conj(L.vz[q]) * az;
        }
      }
      std::sort(list.begin(), list.end());
      for (int i : list) {
        out.inner.push_back(i);
        out.valM.push_back(accM[i]);
        out.valZ.push_back(accZ[i]);
      }
      out.count[j - j0] = static_cast<int>(list.size());
    }
  };
  const int half = nF / 2;
  Part parts[2];
#if MF_HAS_THREADS
  bool secondFailed = false;
  std::thread second([&] {
    try {
      columns(half, nF, parts[1]);
    } catch (const std::bad_alloc&) {
      secondFailed = true;
    }
  });
  try {
    columns(0, half, parts[0]);
  } catch (...) {
    second.join();
    throw;
  }
  second.join();
  if (secondFailed) throw std::bad_alloc();
#else
  columns(0, half, parts[0]);
  columns(half, nF, parts[1]);
#endif
  std::vector<int> outer(nF + 1, 0), inner;
  std::vector<double> valM;
  std::vector<Complex> valZ;
  inner.reserve(parts[0].inner.size() + parts[1].inner.size());
  valM.reserve(inner.capacity());
  valZ.reserve(inner.capacity());
  int j = 0;
  for (Part& part : parts) {
    for (int c : part.count) {
      outer[j + 1] = outer[j] + c;
      ++j;
    }
    inner.insert(inner.end(), part.inner.begin(), part.inner.end());
    valM.insert(valM.end(), part.valM.begin(), part.valM.end());
    valZ.insert(valZ.end(), part.valZ.begin(), part.valZ.end());
    part = Part{};
  }
  const auto nnz = static_cast<Eigen::Index>(inner.size());
  Hm = Eigen::Map<const SpMat>(nF, nF, nnz, outer.data(), inner.data(), valM.data());
  Hz = Eigen::Map<const SpMatC>(nF, nF, nnz, outer.data(), inner.data(), valZ.data());
}

// A nonlinear residual: one of the P terms or a curve term.
struct NonlinearTerm {
  enum Kind { Length, Angle, CurveRate, CurveContinuity, CurveOrthogonality } kind;
  int index = 0;       // into the constraint list
  int faces[2] = {-1, -1};
  double sqrtW = 0;
  int group = kDirection;
};

struct Evaluated {
  double r = 0;
  double grad[6] = {0, 0, 0, 0, 0, 0};  // ∂r/∂(m,p,q) of faces[0], then faces[1]
};

class Problem {
 public:
  Problem(const Mesh& mesh, const Geometry& geo, const MetricConstraints& mc) : mesh_(mesh), geo_(geo), mc_(mc) {}

  Status build();
  bool hasNonlinear() const { return !nl_.empty(); }
  int unknowns() const { return 3 * nF_; }

  // Energy (and per group parts) at x.
  double energy(const VecX& x, double parts[kGroups] = nullptr) const;
  Evaluated evaluate(const NonlinearTerm& term, const VecX& x) const;
  Evaluated evaluateAt(const NonlinearTerm& term, const Vec3d& y0, const Vec3d& y1) const;

  // Newton system of E/2 at x, rhs = Jᵀr: H = JᵀJ (Gauss–Newton) plus the nonlinear residuals'
  // Σ r ∇²r (½ ∇²E exactly, up to the difference step), and Hproj, the same with each term's block
  // projected onto the PSD cone. Both on the fixed pattern of Hlin ∪ the nonlinear blocks ∪ the
  // diagonal (built once in build()): the first call gives H and Hproj that pattern, later calls only
  // overwrite their values (a copy of Hlin's plus the terms' blocks added at precomputed slots; no
  // triplet sort, no sparse sum: fandisk, features + sizing, 0.69 → 0.31 s CPU over 16 iterations).
  void normalEquations(const VecX& x, SpMat& H, SpMat& Hproj, VecX& Jtr) const;
  // The fixed 3#F pattern normalEquations needs (the full Newton system only; built on first use).
  void buildFullPattern();
  // Energy along a line x + α dx: the linear residuals are affine in α, so E_lin(α) = c0 + c1 α + c2 α²
  // per group, computed once (two sparse products); each α then costs only the nonlinear terms.
  struct Line {
    double c[kGroups][3] = {};
    const VecX* x = nullptr;
    const VecX* dx = nullptr;
  };
  Line line(const VecX& x, const VecX& dx) const;
  double energyOnLine(const Line& L, double alpha) const;
  // M's values := A's values + shift on the diagonal (M, A on the fixed pattern).
  void shiftedCopy(const SpMat& A, double shift, SpMat& M) const;
  // Jᵀr of all residuals (½ ∇E).
  void gradientHalf(const VecX& x, VecX& Jtr) const;
  // Jᵀr of the linear residuals alone (½ their gradient).
  void linearGradient(const VecX& x, VecX& Jtr) const;

  // Faces touched by a nonlinear term (sorted, unique): the strip of the curve terms plus the faces of
  // single lengths and angles.
  std::vector<int> nonlinearFaces() const {
    std::vector<int> f;
    for (const auto& t : nl_)
      for (int k = 0; k < 2; ++k)
        if (t.faces[k] >= 0) f.push_back(t.faces[k]);
    std::sort(f.begin(), f.end());
    f.erase(std::unique(f.begin(), f.end()), f.end());
    return f;
  }
  // f(term, ev, nv, B, Bp) for every nonlinear term's Newton block at x (termBlocks).
  template <typename F>
  void forEachTermBlock(const VecX& x, F&& f) const {
    Eigen::Matrix<double, 6, 6> B, Bp;
    for (const auto& t : nl_) {
      Evaluated ev;
      int nv = 0;
      termBlocks(t, x, ev, nv, B, Bp);
      f(t, ev, nv, B, Bp);
    }
  }

  int nF_ = 0;
  double meanDiag_ = 1;
  // The linear part's normal equations, split: A_mᵀA_m m = A_mᵀb_m and A_zᴴA_z z = A_zᴴb_z.
  const SpMat& Hm() const { return Hm_; }
  const SpMatC& Hz() const { return Hz_; }
  const VecX& bmRhs() const { return AmTb_; }
  const VecXC& bzRhs() const { return AzHb_; }

 private:
  const Mesh& mesh_;
  const Geometry& geo_;
  const MetricConstraints& mc_;
  LinearPart lin_;
  SpMatR Am_;
  SpMatRC Az_;
  VecX bm_, AmTb_;
  VecXC bz_, AzHb_;
  SpMat Hm_;
  SpMatC Hz_;
  // The full 3#F real AᵀA (only when there are nonlinear terms) on the union pattern with the
  // nonlinear terms' blocks and the diagonal (explicit zeros where only a nonlinear term sits);
  // slots_[36 k + 6 a + b]: position in its value array of entry (col(a), col(b)) of term k's block;
  // diagSlot_[i]: position of (i, i).
  SpMat Hpattern_;
  std::vector<int> slots_, diagSlot_;
  // The term's Newton block of ½r² (g gᵀ + r ∇²r, B) and its PSD projection (Bp); nv = 3 or 6.
  void termBlocks(const NonlinearTerm& t, const VecX& x, Evaluated& ev, int& nv, Eigen::Matrix<double, 6, 6>& B,
                  Eigen::Matrix<double, 6, 6>& Bp) const;
  // Linear residuals at x (split).
  void linearResiduals(const VecX& x, VecX& rm, VecXC& rz) const;
  std::vector<NonlinearTerm> nl_;

  double transport(int e, int from) const { return transportAngle(mesh_, geo_.thetaBar, e, from); }
  double lnQ(const Vec3d& y, const Vec2& u, Vec3d* grad) const {
    const sym2::QuadFormGrad q = sym2::quadFormExp(fromMpq(y), u, u);
    if (grad) *grad = q.grad / q.value;
    return std::log(q.value);
  }
};

// |D| (E_Sd∪Ad: faces carrying doubles, lengths or angles other than corner sectors), |K| (E_K: faces
// carrying corner sectors) and |A_c| (faces carrying curve constraints), each face counted once per
// group. The constraints' faces must be valid.
struct ConstraintAreas {
  double d = 0, k = 0, c = 0;
};
ConstraintAreas constraintAreas(const MetricConstraints& mc, const FaceData<double>& area) {
  ConstraintAreas a;
  std::vector<char> inD(area.size(), 0), inK(area.size(), 0), inC(area.size(), 0);
  auto mark = [&](std::vector<char>& seen, double& sum, int t) {
    if (!seen[t]) sum += area[t];
    seen[t] = 1;
  };
  for (const auto& d : mc.doubles) mark(inD, a.d, d.face);
  for (const auto& l : mc.lengths) mark(inD, a.d, l.face);
  for (const auto& g : mc.angles) g.corner ? mark(inK, a.k, g.face) : mark(inD, a.d, g.face);
  for (const auto& c : mc.curves) mark(inC, a.c, c.face);
  return a;
}

Status Problem::build() {
  nF_ = static_cast<int>(mesh_.n_faces());
  const int nE = static_cast<int>(mesh_.n_edges());
  const double areaM = geo_.totalArea;
  if (!(areaM > 0)) return Status::invalid("metric: mesh has no area");
  if (static_cast<int>(mc_.cut.size()) != nE) return Status::invalid("metric: constraints do not match the mesh (cut edges)");
  const double lambda = (1 - mc_.omega_c / 100) * mc_.lambda_star;
  if (!(lambda >= 0 && lambda <= 1)) return Status::invalid("metric: λ = (1 − ω_c/100) λ* must lie in [0, 1]");
  for (double w : {mc_.w_s, mc_.w_d, mc_.w_c})
    if (!(w >= 0) || !std::isfinite(w)) return Status::invalid("metric: weights w_s, w_d, w_c must be >= 0");
  auto faceOk = [&](int t) { return t >= 0 && t < nF_; };

  lin_.col.reserve(2 * static_cast<size_t>(nE) + 5 * static_cast<size_t>(nF_) + mc_.scales.size() + mc_.doubles.size());
  lin_.vm.reserve(lin_.col.capacity());
  lin_.vz.reserve(lin_.col.capacity());
  // --- E_s, covariant part: per non-cut interior edge ---
  for (int e = 0; e < nE; ++e) {
    const auto eh = mesh_.edge_handle(e);
    if (mesh_.is_boundary(eh) || mc_.cut[e] || lambda == 0) continue;
    const int i = mesh_.face_handle(mesh_.halfedge_handle(eh, 0)).idx();
    const int j = mesh_.face_handle(mesh_.halfedge_handle(eh, 1)).idx();
    const double w = std::sqrt(lambda * 0.5 * (geo_.area[i] + geo_.area[j]) / areaM);
    const int face[2] = {i, j};
    const double coef[2] = {1, -1};
    const Complex phase[2] = {1, transportPhase(transportMatrix(transport(e, i)))};
    lin_.addRow(2, face, coef, phase, w, Vec3d::Zero(), kSmooth);
  }
  // --- E_s, Laplacian part: per face over non-cut neighbours ---
  if (lambda < 1) {
    for (int t = 0; t < nF_; ++t) {
      const double w = std::sqrt((1 - lambda) * geo_.area[t] / areaM);
      int face[4] = {t, -1, -1, -1};
      double coef[4] = {0, -1, -1, -1};
      Complex phase[4] = {1, 1, 1, 1};
      int nn = 0;
      for (auto h : mesh_.fh_range(mesh_.face_handle(t))) {
        const int e = mesh_.edge_handle(h).idx();
        const auto of = mesh_.opposite_face_handle(h);
        if (!of.is_valid() || mc_.cut[e] || nn == 3) continue;
        ++nn;
        face[nn] = of.idx();
        phase[nn] = transportPhase(transportMatrix(transport(e, t)));
      }
      if (nn == 0) continue;
      coef[0] = nn;
      lin_.addRow(nn + 1, face, coef, phase, w, Vec3d::Zero(), kSmooth);
    }
  }
  // --- E_Ss ---
  double areaS = 0;
  {
    std::vector<char> seen(nF_, 0);
    for (const auto& s : mc_.scales) {
      if (!faceOk(s.face) || !(s.s > 0) || !std::isfinite(s.s)) return Status::invalid("metric: bad scale constraint " + s.source);
      if (!seen[s.face]) areaS += geo_.area[s.face];
      seen[s.face] = 1;
    }
  }
  for (const auto& s : mc_.scales) {
    const double w = std::sqrt(mc_.w_s * geo_.area[s.face] / areaS);
    const Vec3d target(-2 * std::log(s.s), 0, 0);
    lin_.addDiagonal(s.face, w, target, kScale);
  }
  // --- E_Sd∪Ad over |D|, E_K over |K|, E_Ac over |A_c| (the constraints checked first) ---
  for (const auto& d : mc_.doubles)
    if (!faceOk(d.face) || !d.logG.allFinite()) return Status::invalid("metric: bad double constraint " + d.source);
  for (const auto& l : mc_.lengths)
    if (!faceOk(l.face) || !(l.l > 0) || !std::isfinite(l.l) || !l.d.allFinite())
      return Status::invalid("metric: bad length constraint " + l.source);
  for (const auto& a : mc_.angles)
    if (!faceOk(a.face) || !a.d1.allFinite() || !a.d2.allFinite() || (a.d1 + a.d2).norm() < 1e-9 || !(std::abs(a.cosAngle) < 1))
      return Status::invalid("metric: bad angle constraint " + a.source);
  for (const auto& c : mc_.curves)
    if (!faceOk(c.face) || !c.d.allFinite() || !c.n.allFinite() || !std::isfinite(c.r) ||
        (c.faceN >= 0 && (!faceOk(c.faceN) || !(c.hN > 0))) || (c.faceAcross >= 0 && !faceOk(c.faceAcross)))
      return Status::invalid("metric: bad curve constraint " + c.source);
  const ConstraintAreas areas = constraintAreas(mc_, geo_.area);
  const double areaD = areas.d, areaK = areas.k, areaC = areas.c;
  for (const auto& d : mc_.doubles) {
    const double w = std::sqrt(mc_.w_d * geo_.area[d.face] / areaD);
    const Vec3d target = toMpq(d.logG);
    lin_.addDiagonal(d.face, w, target, kDirection);
  }
  for (size_t i = 0; i < mc_.lengths.size(); ++i) {
    const int t = mc_.lengths[i].face;
    nl_.push_back({NonlinearTerm::Length, static_cast<int>(i), {t, -1}, std::sqrt(mc_.w_d * geo_.area[t] / areaD), kDirection});
  }
  for (size_t i = 0; i < mc_.angles.size(); ++i) {
    const AngleConstraint& a = mc_.angles[i];
    const double w = a.corner ? std::sqrt(mc_.w_k * geo_.area[a.face] / areaK) : std::sqrt(mc_.w_d * geo_.area[a.face] / areaD);
    nl_.push_back({NonlinearTerm::Angle, static_cast<int>(i), {a.face, -1}, w, kDirection});
  }
  // --- E_Ac ---
  for (size_t i = 0; i < mc_.curves.size(); ++i) {
    const CurveConstraint& c = mc_.curves[i];
    if (c.faceN >= 0)
      nl_.push_back({NonlinearTerm::CurveRate, static_cast<int>(i), {c.face, c.faceN},
                     std::sqrt(mc_.w_c * geo_.area[c.face] / areaC), kCurve});
    if (mc_.w_perp > 0)
      nl_.push_back({NonlinearTerm::CurveOrthogonality, static_cast<int>(i), {c.face, -1},
                     std::sqrt(mc_.w_perp * geo_.area[c.face] / areaC), kCurve});
    if (c.faceAcross >= 0)
      nl_.push_back({NonlinearTerm::CurveContinuity, static_cast<int>(i), {c.face, c.faceAcross},
                     std::sqrt(mc_.w_c * 0.5 * (geo_.area[c.face] + geo_.area[c.faceAcross]) / areaC), kCurve});
  }
  // --- gauge ---
  for (int t = 0; t < nF_; ++t) {
    const double w = std::sqrt(kGaugeWeight * geo_.area[t] / areaM);
    lin_.addDiagonal(t, w, Vec3d::Zero(), kGauge);
  }

  const auto nnzA = static_cast<Eigen::Index>(lin_.col.size());
  Am_ = Eigen::Map<const SpMatR>(lin_.rows, nF_, nnzA, lin_.outer.data(), lin_.col.data(), lin_.vm.data());
  Az_ = Eigen::Map<const SpMatRC>(lin_.rows, nF_, nnzA, lin_.outer.data(), lin_.col.data(), lin_.vz.data());
  bm_ = Eigen::Map<const VecX>(lin_.bm.data(), lin_.rows);
  bz_ = Eigen::Map<const VecXC>(lin_.bz.data(), lin_.rows);
  normalMatrices(lin_, nF_, Hm_, Hz_);
  AmTb_ = Am_.transpose() * bm_;
  AzHb_ = Az_.adjoint() * bz_;
  lin_.col = {};
  lin_.vm = {};
  lin_.vz = {};
  lin_.outer = {};
  double sum = 0;
  for (int t = 0; t < nF_; ++t) sum += Hm_.coeff(t, t) + 2 * Hz_.coeff(t, t).real();
  meanDiag_ = sum / std::max(1, 3 * nF_);
  return Status::success();
}

void Problem::buildFullPattern() {
  if (!nl_.empty() && Hpattern_.rows() == 0) {
    // The real 3#F form: m → (3i, 3j); α + iβ → [[α, −β], [β, α]] on (p, q).
    std::vector<Triplet> trip;
    trip.reserve(Hm_.nonZeros() + 4 * Hz_.nonZeros());
    for (int j = 0; j < nF_; ++j) {
      for (SpMat::InnerIterator it(Hm_, j); it; ++it) trip.emplace_back(3 * it.row(), 3 * j, it.value());
      for (SpMatC::InnerIterator it(Hz_, j); it; ++it) {
        const int i = static_cast<int>(it.row());
        const double al = it.value().real(), be = it.value().imag();
        trip.emplace_back(3 * i + 1, 3 * j + 1, al);
        trip.emplace_back(3 * i + 2, 3 * j + 2, al);
        trip.emplace_back(3 * i + 2, 3 * j + 1, be);
        trip.emplace_back(3 * i + 1, 3 * j + 2, -be);
      }
    }
    // Union pattern: Hlin's entries, every nonlinear term's block (explicit zeros), the diagonal.
    for (const auto& t : nl_) {
      const int nv = t.faces[1] >= 0 ? 6 : 3;
      for (int a = 0; a < nv; ++a)
        for (int b = 0; b < nv; ++b) trip.emplace_back(3 * t.faces[a / 3] + a % 3, 3 * t.faces[b / 3] + b % 3, 0.0);
    }
    for (int i = 0; i < 3 * nF_; ++i) trip.emplace_back(i, i, 0.0);
    Hpattern_.resize(3 * nF_, 3 * nF_);
    Hpattern_.setFromTriplets(trip.begin(), trip.end());
    Hpattern_.makeCompressed();
    auto slot = [&](int row, int col) {
      const int* first = Hpattern_.innerIndexPtr() + Hpattern_.outerIndexPtr()[col];
      const int* last = Hpattern_.innerIndexPtr() + Hpattern_.outerIndexPtr()[col + 1];
      return static_cast<int>(std::lower_bound(first, last, row) - Hpattern_.innerIndexPtr());
    };
    slots_.assign(36 * nl_.size(), -1);
    for (size_t k = 0; k < nl_.size(); ++k) {
      const NonlinearTerm& t = nl_[k];
      const int nv = t.faces[1] >= 0 ? 6 : 3;
      for (int a = 0; a < nv; ++a)
        for (int b = 0; b < nv; ++b)
          slots_[36 * k + 6 * a + b] = slot(3 * t.faces[a / 3] + a % 3, 3 * t.faces[b / 3] + b % 3);
    }
    diagSlot_.resize(3 * nF_);
    for (int i = 0; i < 3 * nF_; ++i) diagSlot_[i] = slot(i, i);
  }
}

Evaluated Problem::evaluate(const NonlinearTerm& term, const VecX& x) const {
  const Vec3d y0 = x.segment<3>(3 * term.faces[0]);
  const Vec3d y1 = term.faces[1] >= 0 ? Vec3d(x.segment<3>(3 * term.faces[1])) : Vec3d::Zero();
  return evaluateAt(term, y0, y1);
}

// The term at (m, p, q) = y0 on faces[0] and y1 on faces[1] (unused for single-face terms).
Evaluated Problem::evaluateAt(const NonlinearTerm& term, const Vec3d& y0, const Vec3d& y1) const {
  Evaluated ev;
  Vec3d g0, g1, g2;
  switch (term.kind) {
    case NonlinearTerm::Length: {
      // P(d, d, c) = ln|2d|² − ln(2|d|² + 2c) = ln 2 + ln Q − ln(Q + c), c = 1/l²   (Eq. 7 with Eq. 3)
      const LengthConstraint& L = mc_.lengths[term.index];
      const sym2::QuadFormGrad q = sym2::quadFormExp(fromMpq(y0), L.d, L.d);
      const double c = 1 / (L.l * L.l);
      if (mc_.length_penalty == LengthPenalty::Log || (mc_.length_penalty == LengthPenalty::Hybrid && q.value > c)) {
        // ½ (ln Q − ln c): P's first-order form at its zero, without P's saturation (metric_constraints.h);
        // Hybrid takes it only where the metric is too short along d (Q > c), P elsewhere.
        ev.r = 0.5 * (std::log(q.value) - std::log(c));
        const Vec3d g = (0.5 / q.value) * q.grad;
        for (int k = 0; k < 3; ++k) ev.grad[k] = g[k];
        break;
      }
      ev.r = std::log(2.0) + std::log(q.value) - std::log(q.value + c);
      const Vec3d g = (1 / q.value - 1 / (q.value + c)) * q.grad;
      for (int k = 0; k < 3; ++k) ev.grad[k] = g[k];
      break;
    }
    case NonlinearTerm::Angle:
    case NonlinearTerm::CurveOrthogonality: {
      // P = ln|d1+d2|² − ln(|d1|² + |d2|² + 2γ|d1||d2|)   (Eq. 7 with Eq. 1 / Eq. 10's angle); for a
      // curve face d1 = d, d2 = n, γ = 0 (dᵀgn = 0).
      Vec2 d1 = Vec2::Zero(), d2 = Vec2::Zero();
      double gam = 0;
      if (term.kind == NonlinearTerm::Angle) {
        const AngleConstraint& a = mc_.angles[term.index];
        d1 = a.d1, d2 = a.d2, gam = a.cosAngle;
      } else {
        const CurveConstraint& c = mc_.curves[term.index];
        d1 = c.d, d2 = c.n;
      }
      const Mat2 L = fromMpq(y0);
      const sym2::QuadFormGrad qs = sym2::quadFormExp(L, d1 + d2, d1 + d2);
      const sym2::QuadFormGrad q1 = sym2::quadFormExp(L, d1, d1), q2 = sym2::quadFormExp(L, d2, d2);
      const double s12 = std::sqrt(q1.value * q2.value);
      const double den = q1.value + q2.value + 2 * gam * s12;
      ev.r = std::log(qs.value) - std::log(den);
      Vec3d dden = q1.grad + q2.grad;
      if (gam != 0) dden += gam * (std::sqrt(q2.value / q1.value) * q1.grad + std::sqrt(q1.value / q2.value) * q2.grad);
      const Vec3d g = qs.grad / qs.value - dden / den;
      for (int k = 0; k < 3; ++k) ev.grad[k] = g[k];
      break;
    }
    case NonlinearTerm::CurveRate: {
      // [(ln|d|²_{t_n} − ln|d|²_t) / h_n − 2r]: finite difference of Eq. 6 along n.
      const CurveConstraint& c = mc_.curves[term.index];
      const Vec2 dn = rotation(transport(c.edgeN, c.face)) * c.d;
      const double ft = lnQ(y0, c.d, &g0), fn = lnQ(y1, dn, &g1);
      ev.r = (fn - ft) / c.hN - 2 * c.r;
      for (int k = 0; k < 3; ++k) {
        ev.grad[k] = -g0[k] / c.hN;
        ev.grad[3 + k] = g1[k] / c.hN;
      }
      break;
    }
    case NonlinearTerm::CurveContinuity: {
      const CurveConstraint& c = mc_.curves[term.index];
      const Vec2 dx = rotation(transport(c.edgeAcross, c.face)) * c.d;
      const double ft = lnQ(y0, c.d, &g0), fx = lnQ(y1, dx, &g1);
      ev.r = ft - fx;
      for (int k = 0; k < 3; ++k) {
        ev.grad[k] = g0[k];
        ev.grad[3 + k] = -g1[k];
      }
      break;
    }
  }
  // (a, b, c) → (m, p, q) derivatives, then the weight.
  for (int blk = 0; blk < 2; ++blk) {
    const Vec3d g = gradToMpq(Vec3d(ev.grad[3 * blk], ev.grad[3 * blk + 1], ev.grad[3 * blk + 2]));
    for (int k = 0; k < 3; ++k) ev.grad[3 * blk + k] = g[k];
  }
  ev.r *= term.sqrtW;
  for (double& g : ev.grad) g *= term.sqrtW;
  return ev;
}

void Problem::linearResiduals(const VecX& x, VecX& rm, VecXC& rz) const {
  VecX m(nF_);
  VecXC z(nF_);
  for (int t = 0; t < nF_; ++t) {
    m[t] = x[3 * t];
    z[t] = {x[3 * t + 1], x[3 * t + 2]};
  }
  rm = Am_ * m - bm_;
  rz = Az_ * z - bz_;
}

double Problem::energy(const VecX& x, double parts[kGroups]) const {
  VecX rm;
  VecXC rz;
  linearResiduals(x, rm, rz);
  double p[kGroups] = {0, 0, 0, 0, 0};
  for (int i = 0; i < lin_.rows; ++i) p[lin_.group[i]] += rm[i] * rm[i] + std::norm(rz[i]);
  for (const auto& t : nl_) {
    const Evaluated ev = evaluate(t, x);
    p[t.group] += ev.r * ev.r;
  }
  double E = 0;
  for (int g = 0; g < kGroups; ++g) {
    E += p[g];
    if (parts) parts[g] = p[g];
  }
  return E;
}

Problem::Line Problem::line(const VecX& x, const VecX& dx) const {
  Line L;
  L.x = &x;
  L.dx = &dx;
  VecX rm;
  VecXC rz;
  linearResiduals(x, rm, rz);
  VecX dm(nF_);
  VecXC dz(nF_);
  for (int t = 0; t < nF_; ++t) {
    dm[t] = dx[3 * t];
    dz[t] = {dx[3 * t + 1], dx[3 * t + 2]};
  }
  const VecX am = Am_ * dm;
  const VecXC az = Az_ * dz;
  for (int i = 0; i < lin_.rows; ++i) {
    double* c = L.c[lin_.group[i]];
    c[0] += rm[i] * rm[i] + std::norm(rz[i]);
    c[1] += 2 * (rm[i] * am[i] + std::real(std::conj(rz[i]) * az[i]));
    c[2] += am[i] * am[i] + std::norm(az[i]);
  }
  return L;
}

double Problem::energyOnLine(const Line& L, double alpha) const {
  double E = 0;
  for (int g = 0; g < kGroups; ++g) E += L.c[g][0] + alpha * (L.c[g][1] + alpha * L.c[g][2]);
  const VecX& x = *L.x;
  const VecX& dx = *L.dx;
  for (const auto& t : nl_) {
    const Vec3d y0 = x.segment<3>(3 * t.faces[0]) + alpha * dx.segment<3>(3 * t.faces[0]);
    const Vec3d y1 = t.faces[1] >= 0 ? Vec3d(x.segment<3>(3 * t.faces[1]) + alpha * dx.segment<3>(3 * t.faces[1]))
                                     : Vec3d::Zero();
    const double r = evaluateAt(t, y0, y1).r;
    E += r * r;
  }
  return E;
}

void Problem::linearGradient(const VecX& x, VecX& Jtr) const {
  VecX rm;
  VecXC rz;
  linearResiduals(x, rm, rz);
  const VecX gm = Am_.transpose() * rm;
  const VecXC gz = Az_.adjoint() * rz;
  Jtr.resize(3 * nF_);
  for (int t = 0; t < nF_; ++t) {
    Jtr[3 * t] = gm[t];
    Jtr[3 * t + 1] = gz[t].real();
    Jtr[3 * t + 2] = gz[t].imag();
  }
}

void Problem::gradientHalf(const VecX& x, VecX& Jtr) const {
  linearGradient(x, Jtr);
  for (const auto& t : nl_) {
    const Evaluated ev = evaluate(t, x);
    const int nv = t.faces[1] >= 0 ? 6 : 3;
    for (int k = 0; k < nv; ++k) Jtr[3 * t.faces[k / 3] + k % 3] += ev.grad[k] * ev.r;
  }
}

void Problem::termBlocks(const NonlinearTerm& t, const VecX& x, Evaluated& ev, int& nv, Eigen::Matrix<double, 6, 6>& B,
                         Eigen::Matrix<double, 6, 6>& Bp) const {
  ev = evaluate(t, x);
  nv = t.faces[1] >= 0 ? 6 : 3;
  double S[6][6];
  for (int k = 0; k < nv; ++k)
    for (int l = 0; l < nv; ++l) S[k][l] = 0;
  if (ev.r != 0) {
    // r ∇²r by central differences of the analytic gradient (step kHessianStep, error O(h²)).
    const Vec3d y0 = x.segment<3>(3 * t.faces[0]);
    const Vec3d y1 = nv == 6 ? Vec3d(x.segment<3>(3 * t.faces[1])) : Vec3d::Zero();
    for (int l = 0; l < nv; ++l) {
      Vec3d a0 = y0, a1 = y1, b0 = y0, b1 = y1;
      (l < 3 ? a0 : a1)[l % 3] += kHessianStep;
      (l < 3 ? b0 : b1)[l % 3] -= kHessianStep;
      const Evaluated ep = evaluateAt(t, a0, a1), em = evaluateAt(t, b0, b1);
      for (int k = 0; k < nv; ++k) S[k][l] = ev.r * (ep.grad[k] - em.grad[k]) / (2 * kHessianStep);
    }
  }
  // The term's Hessian of ½r², g gᵀ + r ∇²r, projected onto the positive semidefinite cone
  // (eigenvalues clamped at 0): the sum with the positive definite linear part then is positive
  // definite without a global damping shift (which would also damp the smooth long-range modes that
  // carry the sizes into the interior); where every term is convex it is Newton's exact Hessian.
  for (int k = 0; k < nv; ++k)
    for (int l = 0; l < nv; ++l) B(k, l) = ev.grad[k] * ev.grad[l] + 0.5 * (S[k][l] + S[l][k]);
  Bp = B;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(B.topLeftCorner(nv, nv));
  if (es.info() == Eigen::Success && es.eigenvalues()[0] < 0) {
    const Eigen::VectorXd lam = es.eigenvalues().cwiseMax(0.0);
    Bp.topLeftCorner(nv, nv) = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
  }
}

void Problem::normalEquations(const VecX& x, SpMat& H, SpMat& Hproj, VecX& Jtr) const {
  linearGradient(x, Jtr);
  const Eigen::Index nnz = Hpattern_.nonZeros();
  if (H.nonZeros() != nnz || H.rows() != Hpattern_.rows()) H = Hpattern_;
  else std::copy(Hpattern_.valuePtr(), Hpattern_.valuePtr() + nnz, H.valuePtr());
  if (Hproj.nonZeros() != nnz || Hproj.rows() != Hpattern_.rows()) Hproj = Hpattern_;
  else std::copy(Hpattern_.valuePtr(), Hpattern_.valuePtr() + nnz, Hproj.valuePtr());
  double* vH = H.valuePtr();
  double* vP = Hproj.valuePtr();
  Eigen::Matrix<double, 6, 6> B, Bp;
  for (size_t i = 0; i < nl_.size(); ++i) {
    const NonlinearTerm& t = nl_[i];
    Evaluated ev;
    int nv = 0;
    termBlocks(t, x, ev, nv, B, Bp);
    const int* sl = &slots_[36 * i];
    for (int k = 0; k < nv; ++k) {
      Jtr[3 * t.faces[k / 3] + k % 3] += ev.grad[k] * ev.r;
      for (int l = 0; l < nv; ++l) {
        vH[sl[6 * k + l]] += B(k, l);
        vP[sl[6 * k + l]] += Bp(k, l);
      }
    }
  }
}

void Problem::shiftedCopy(const SpMat& A, double shift, SpMat& M) const {
  if (M.nonZeros() != A.nonZeros() || M.rows() != A.rows()) M = A;
  else std::copy(A.valuePtr(), A.valuePtr() + A.nonZeros(), M.valuePtr());
  for (int s : diagSlot_) M.valuePtr()[s] += shift;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(v.size() - 1, i + 1);
  return v[i] + (pos - i) * (v[j] - v[i]);
}

double meanOr(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double a : v) s += a;
  return s / v.size();
}

// Table 1 / Fig. 6 diagnostics at metric x (see MetricResult).
void diagnostics(const MetricConstraints& mc, const VecX& x, MetricResult& out) {
  const int nF = static_cast<int>(x.size() / 3);
  auto gOf = [&](int t) { return expSym(faceLog(x, t)); };
  auto lenG = [](const Mat2& g, const Vec2& d) { return 1 / std::sqrt(d.dot(g * d)); };
  auto angG = [](const Mat2& g, const Vec2& d1, const Vec2& d2) {
    const double c = d1.dot(g * d2) / std::sqrt(d1.dot(g * d1) * d2.dot(g * d2));
    return std::acos(std::clamp(c, -1.0, 1.0));
  };
  std::vector<double> size, angle, align, align0;
  // Per face: the largest deviation of any constraint on it (NaN where there is none).
  out.face_size_deviation_pct.assign(nF, kNaN);
  out.face_angle_deviation_deg.assign(nF, kNaN);
  auto record = [](std::vector<double>& all, std::vector<double>& perFace, int face, double v) {
    all.push_back(v);
    double& f = perFace[face];
    if (std::isnan(f) || v > f) f = v;
  };
  auto addSize = [&](int face, double v) { record(size, out.face_size_deviation_pct, face, v); };
  auto addAngle = [&](int face, double v) { record(angle, out.face_angle_deviation_deg, face, v); };
  for (const auto& l : mc.lengths) addSize(l.face, std::abs(lenG(gOf(l.face), l.d) - l.l) / l.l * 100);
  for (const auto& s : mc.scales) {
    const Mat2 g = gOf(s.face);
    const double tr = g.trace(), det = g(0, 0) * g(1, 1) - g(0, 1) * g(1, 0);
    const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    for (double lam : {tr / 2 + disc, tr / 2 - disc}) addSize(s.face, std::abs(1 / std::sqrt(lam) - s.s) / s.s * 100);
  }
  for (const auto& d : mc.doubles) {
    const Mat2 g = gOf(d.face);
    const double l1 = d.F.col(0).norm(), l2 = d.F.col(1).norm();
    const Vec2 d1 = d.F.col(0) / l1, d2 = d.F.col(1) / l2;
    addSize(d.face, std::abs(lenG(g, d1) - l1) / l1 * 100);
    addSize(d.face, std::abs(lenG(g, d2) - l2) / l2 * 100);
    addAngle(d.face, std::abs(angG(g, d1, d2) - std::acos(d.cosAngle)) * 180 / kPi);
    Mat2 C;
    C << 1, d.cosAngle, d.cosAngle, 1;
    align.push_back((d.F.transpose() * g * d.F - C).squaredNorm());
    align0.push_back((d.F.transpose() * d.F - C).squaredNorm());
  }
  for (const auto& a : mc.angles) addAngle(a.face, std::abs(angG(gOf(a.face), a.d1, a.d2) - std::acos(a.cosAngle)) * 180 / kPi);
  out.size_deviation_pct = meanOr(size);
  out.angle_deviation_deg = meanOr(angle);
  out.alignment_error_p50 = percentile(align, 0.5);
  out.alignment_error_p90 = percentile(align, 0.9);
  out.alignment_error_initial_p50 = percentile(align0, 0.5);
  out.alignment_error_initial_p90 = percentile(align0, 0.9);
}


// ---------------------------------------------------------------- the linear part, split
// In (m, p, q) coordinates the linear residuals never couple m with (p, q), and on z = p + iq the
// transport is a phase (LinearPart), so the normal equations AᵀA x = Aᵀb split exactly into a real
// #F system for m and a complex Hermitian #F system for z — each with the scalar face-adjacency
// pattern, a third of the unknowns of the interleaved form and a quarter of its factor's entries.
struct SplitSystem {
  const SpMat& Hm;
  const SpMatC& Hz;
  const VecX& bm;
  const VecXC& bz;
};

// Rows from which a CG step is split over two threads. Not in wasm: there handing a step of a
// fraction of a millisecond to the other thread and waking this one costs more than it saves — the
// threaded module's curvature rows (bench_metric's, 354–465 iterations) ran slower split than
// single-threaded: dragon 0.28 s against 0.23–0.24, igea 2.77 against 2.60–2.66 (polling instead of
// sleeping between steps made it worse, and fandisk's factorizations too: 4.8 → 6.3 s).
#ifdef __EMSCRIPTEN__
constexpr int kTwoHalvesMinRows = std::numeric_limits<int>::max();
#else
constexpr int kTwoHalvesMinRows = 8192;
#endif

// Runs body(begin, end) over [0, n): the second half on the helper thread, if there is one (the bodies
// are arithmetic on preallocated vectors: they do not throw).
template <typename Body>
void overTwoHalves(int n, HalfWorker* helper, const Body& body) {
  if (helper) {
    helper->run([&] { body(n / 2, n); });
    body(0, n / 2);
    helper->wait();
    return;
  }
  body(0, n);
}

// Jacobi-preconditioned CG on A x = b, A symmetric / Hermitian positive definite with both
// triangles stored, from the guess in x: the iterates of Eigen's ConjugateGradient<A, Lower|Upper>
// bit for bit — the same vector operations and reductions (single-threaded, Eigen's own), and each
// entry of a product A p summed in the order Eigen's sparse product sums it (real: the row of
// Aᵀ = A, i.e. A's column, from zero; complex: A's row by ascending column, from zero; the initial
// residual from b) — with the products and the vector updates split over two threads by rows
// (natively). igea's doubles (268,686 unknowns, 354 iterations over m and z; Eigen's product is
// single-threaded): bench_metric --runs 3, 3 pairs side by side, the m and z blocks of Eigen's CG on
// two threads 2.51 / 2.42 / 2.60 s → 1.92 / 1.86 / 1.96 s, the same iterations and final energy
// (every shared mesh's quads byte-identical). Returns the iterations; converged as Eigen's Success
// (relative residual ‖b − A x‖/‖b‖ ≤ tolerance).
template <typename Scalar>
int jacobiCg(const Eigen::SparseMatrix<Scalar>& A, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& b, double tolerance,
             int maxIterations, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& x, bool& converged) {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  constexpr bool kComplex = Eigen::NumTraits<Scalar>::IsComplex;
  const int n = static_cast<int>(A.cols());
  if (!A.isCompressed()) {  // the raw arrays below are a compressed matrix's
    Eigen::SparseMatrix<Scalar> compressed = A;
    compressed.makeCompressed();
    return jacobiCg(compressed, b, tolerance, maxIterations, x, converged);
  }
  // Rows of A in ascending column order: A's columns (real symmetric, as Eigen reads it) or a row-major copy.
  Eigen::SparseMatrix<Scalar, Eigen::RowMajor> rowCopy;
  if (kComplex) rowCopy = A;
  const int* outer = kComplex ? rowCopy.outerIndexPtr() : A.outerIndexPtr();
  const int* inner = kComplex ? rowCopy.innerIndexPtr() : A.innerIndexPtr();
  const Scalar* value = kComplex ? rowCopy.valuePtr() : A.valuePtr();
  Eigen::DiagonalPreconditioner<Scalar> precond;
  precond.compute(A);
  // One helper thread for the whole solve: a thread started per step cost more than the step in wasm.
  std::optional<HalfWorker> twoHalves;
  if (n >= kTwoHalvesMinRows) twoHalves.emplace();
  HalfWorker* helper = twoHalves ? &*twoHalves : nullptr;
  auto product = [&](const Vector& v, Vector& out) {  // out = A v
    overTwoHalves(n, helper, [&](int i0, int i1) {
      for (int i = i0; i < i1; ++i) {
        Scalar sum(0);
        for (int q = outer[i]; q < outer[i + 1]; ++q) sum += value[q] * v[inner[q]];
        out[i] = sum;
      }
    });
  };
  Vector residual(n);  // b − A x
  overTwoHalves(n, helper, [&](int i0, int i1) {
    for (int i = i0; i < i1; ++i) {
      if (kComplex) {  // Eigen: b, then each entry's product with −x added
        Scalar r = b[i];
        for (int q = outer[i]; q < outer[i + 1]; ++q) r += value[q] * (Scalar(-1) * x[inner[q]]);
        residual[i] = r;
      } else {  // Eigen: the row's sum from zero, subtracted from b
        Scalar sum(0);
        for (int q = outer[i]; q < outer[i + 1]; ++q) sum += value[q] * x[inner[q]];
        residual[i] = b[i] + Scalar(-1) * sum;
      }
    }
  });
  converged = true;
  const double bNorm2 = b.squaredNorm();
  if (bNorm2 == 0) {
    x.setZero();
    return 0;
  }
  const double threshold = std::max(tolerance * tolerance * bNorm2, std::numeric_limits<double>::min());
  double residualNorm2 = residual.squaredNorm();
  if (residualNorm2 < threshold) return 0;
  Vector p(n), z(n), Ap(n);
  p = precond.solve(residual);
  double absNew = Eigen::numext::real(residual.dot(p));
  // One iteration per call of a function of its own (not inlined): a wasm engine runs a function in
  // its baseline tier until it is called again after its optimized code is ready, so the iterations
  // inlined in jacobiCg's single call would all run unoptimized (igea's metric in node: 5.9 s, 3.8 s
  // with every function optimized from the start, node --no-liftoff). Returns true once converged.
  auto iterate = [&]() __attribute__((noinline)) -> bool {
    product(p, Ap);
    const Scalar alpha = absNew / p.dot(Ap);
    overTwoHalves(n, helper, [&](int i0, int i1) {
      x.segment(i0, i1 - i0) += alpha * p.segment(i0, i1 - i0);
      residual.segment(i0, i1 - i0) -= alpha * Ap.segment(i0, i1 - i0);
    });
    residualNorm2 = residual.squaredNorm();
    if (residualNorm2 < threshold) return true;
    z = precond.solve(residual);
    const double absOld = absNew;
    absNew = Eigen::numext::real(residual.dot(z));
    const double beta = absNew / absOld;
    overTwoHalves(n, helper, [&](int i0, int i1) { p.segment(i0, i1 - i0) = z.segment(i0, i1 - i0) + beta * p.segment(i0, i1 - i0); });
    return false;
  };
  int k = 0;
  for (; k < maxIterations; ++k)
    if (iterate()) break;
  converged = std::sqrt(residualNorm2 / bNorm2) <= tolerance;
  return k;
}

// Solves the split system: directly (SupernodalCholesky, real for m and complex Hermitian for z; measured
// against Eigen's SimplicialLDLT, factorization CPU s: bunny 0.105 → 0.091, dragon 0.173 → 0.158,
// skull 5.59 → 3.54) or by Jacobi-preconditioned CG
// from the guess x (stopping when each block's residual ≤ residualTarget / √2, so the whole gradient
// 2‖AᵀA x − Aᵀb‖ ≤ 2 residualTarget). Returns false when the method failed (CG: iteration cap).
bool solveSplit(const SplitSystem& S, bool useCG, double residualTarget, int cgMaxIterations, VecX& x,
                MetricResult& res) {
  const int nF = static_cast<int>(S.bm.size());
  VecX m(nF);
  VecXC z(nF);
  for (int t = 0; t < nF; ++t) {
    m[t] = x[3 * t];
    z[t] = {x[3 * t + 1], x[3 * t + 2]};
  }
  if (useCG) {
    CpuTimer ts;
    const double target = residualTarget / std::sqrt(2.0);
    bool okm = true, okz = true;
    int itm = 0, itz = 0;
    if (const double bn = S.bm.norm(); bn > 0)
      itm = jacobiCg(S.Hm, S.bm, target / bn, cgMaxIterations, m, okm);
    else
      m.setZero();
    if (const double bn = S.bz.norm(); bn > 0)
      itz = jacobiCg(S.Hz, S.bz, target / bn, cgMaxIterations, z, okz);
    else
      z.setZero();
    res.cg_iterations += itm + itz;
    const bool ok = okm && okz;
    res.time_solve_s += ts.seconds();
    if (!ok) return false;
  } else {
    CpuTimer tf;
    SupernodalCholesky<double> lm;
    SupernodalCholesky<Complex> lz;
    const bool okm = lm.compute(S.Hm).ok(), okz = lz.compute(S.Hz).ok();
    res.time_factor_s += tf.seconds();
    res.factorizations += 2;
    if (!okm || !okz) return false;
    CpuTimer ts;
    m = lm.solve(S.bm);
    z = lz.solve(S.bz);
    res.time_solve_s += ts.seconds();
  }
  for (int t = 0; t < nF; ++t) {
    x[3 * t] = m[t];
    x[3 * t + 1] = z[t].real();
    x[3 * t + 2] = z[t].imag();
  }
  return x.allFinite();
}

std::string sci(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}


// CG on A x = b (Hermitian positive definite, #F) preconditioned by A's dense block on the faces S
// (exact there: the stiff curve terms couple only strip faces) and A's diagonal elsewhere; from x = 0
// to ‖Ax − b‖ ≤ kStripStartCgTolerance ‖b‖ (a start only: it is kept only when it lowers E), at most
// kStripJacobiCgIterations. false when it did not get there or the block is not positive definite.
constexpr double kStripStartCgTolerance = 1e-6;
template <typename Scalar>
bool stripBlockCg(const Eigen::SparseMatrix<Scalar>& A, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& b,
                  const std::vector<int>& S, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& x, MetricResult& res) {
  using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const int n = static_cast<int>(A.rows()), nS = static_cast<int>(S.size());
  std::vector<int> loc(n, -1);
  for (int a = 0; a < nS; ++a) loc[S[a]] = a;
  Dense ASS = Dense::Zero(nS, nS);
  Eigen::VectorXd invDiag(n);
  for (int j = 0; j < n; ++j)
    for (typename Eigen::SparseMatrix<Scalar>::InnerIterator it(A, j); it; ++it) {
      if (it.row() == j) invDiag[j] = 1 / std::real(it.value());
      if (loc[j] >= 0 && loc[it.row()] >= 0) ASS(loc[it.row()], loc[j]) = it.value();
    }
  Eigen::LLT<Dense> llt(ASS);
  if (llt.info() != Eigen::Success || !invDiag.allFinite()) return false;
  auto precondition = [&](const Vec& r) {
    Vec z = r.cwiseProduct(invDiag.template cast<Scalar>());
    Vec rS(nS);
    for (int a = 0; a < nS; ++a) rS[a] = r[S[a]];
    const Vec zS = llt.solve(rS);
    for (int a = 0; a < nS; ++a) z[S[a]] = zS[a];
    return z;
  };
  x = Vec::Zero(n);
  Vec r = b, z = precondition(r), p = z;
  Scalar rz = r.dot(z);
  const double target = kStripStartCgTolerance * b.norm();
  for (int k = 0; k < kStripJacobiCgIterations; ++k) {
    if (r.norm() <= target) return x.allFinite();
    const Vec Ap = A * p;
    const Scalar a = rz / p.dot(Ap);
    x += a * p;
    r -= a * Ap;
    ++res.cg_iterations;
    z = precondition(r);
    const Scalar rzNew = r.dot(z);
    p = z + (rzNew / rz) * p;
    rz = rzNew;
  }
  return r.norm() <= target && x.allFinite();
}

// ---------------------------------------------------------------- Newton systems
// The Newton loop (optimizeMetric) needs, at each iterate, the gradient Jᵀr, products with Newton's
// matrix H and with its projected form Hproj (each with or without the Levenberg–Marquardt shift), and
// a preconditioner that solves the shifted projected system. Two implementations:
//  - FullNewtonSystem: H, Hproj assembled as sparse 3#F matrices on the fixed pattern, the projected
//    one factorized by SupernodalCholesky (the whole system, each time a fresh factorization is asked for);
//    the shift is on every unknown.
//  - StripNewtonSystem: the constant linear part factorized once, the nonlinear terms' faces (the strip
//    S) handled exactly by a small dense Schur complement (below); the shift is on the strip unknowns
//    only (the rest enter only quadratic terms, whose model is exact).
class NewtonSystem {
 public:
  virtual ~NewtonSystem() = default;
  // Jᵀr at x, and this iterate's H, Hproj.
  virtual void assemble(const VecX& x, VecX& Jtr) = 0;
  // The Levenberg–Marquardt shift (μ · mean diagonal) of the products with shift and the factorization.
  virtual void setShift(double shift) = 0;
  // (Hproj or H) v, with the shift when shifted.
  virtual VecX apply(const VecX& v, bool projected, bool shifted) const = 0;
  // Factorizes Hproj + shift (the preconditioner); false when it is not positive definite.
  virtual bool factor() = 0;
  virtual bool factorized() const = 0;
  virtual VecX precondition(const VecX& r) const = 0;
  // A fresh factorization is cheap (the dense strip block): no reuse of an earlier iteration's.
  virtual bool cheapFactor() const = 0;
  // CG iterations allowed per Newton step with this preconditioner.
  virtual int cgCap() const { return kFrozenCgIterations; }
};

class FullNewtonSystem : public NewtonSystem {
 public:
  explicit FullNewtonSystem(Problem& pb) : pb_(pb) { pb.buildFullPattern(); }
  void assemble(const VecX& x, VecX& Jtr) override { pb_.normalEquations(x, H_, Hproj_, Jtr); }
  void setShift(double shift) override {
    pb_.shiftedCopy(H_, shift, M_);
    pb_.shiftedCopy(Hproj_, shift, Mp_);
  }
  VecX apply(const VecX& v, bool projected, bool shifted) const override {
    const SpMat& A = projected ? (shifted ? Mp_ : Hproj_) : (shifted ? M_ : H_);
    return A * v;
  }
  bool factor() override {
    if (!analyzed_) {
      if (!ldlt_.analyzePattern(Mp_).ok()) return false;
      analyzed_ = true;
    }
    return ldlt_.factorize(Mp_).ok();
  }
  bool factorized() const override { return ldlt_.factorized(); }
  VecX precondition(const VecX& r) const override { return ldlt_.solve(r); }
  bool cheapFactor() const override { return false; }

 private:
  const Problem& pb_;
  SpMat H_, Hproj_, M_, Mp_;
  // Supernodal Cholesky of the 3#F Newton system (its 3×3 face blocks make wide supernodes); it
  // refuses a matrix that is not positive definite, which raises the damping.
  SupernodalCholesky<double> ldlt_;
  bool analyzed_ = false;
};

// The strip system. Order the unknowns as R (faces without nonlinear terms) and S (the strip faces,
// all three unknowns). The nonlinear terms and the shift only touch the S block, so
//   Hproj + shift = [[L_RR, L_RS], [L_SR, L_SS + N_S + shift I]],
// with L the constant linear part (JᵀJ of smoothness, scales, doubles, gauge). L_RR splits exactly into
// the real m system and the complex z = p + iq system on R (LinearPart), factorized once; the Schur
// complement Σ₀ = L_SS − L_SR L_RR⁻¹ L_RS (dense, 3|S|, from the two split ones) is computed once too,
// and each factorization is only the dense Cholesky of Σ₀ + N_S + shift I. A solve is then exact:
//   y_R = L_RR⁻¹ b_R,  x_S = (Σ₀ + N_S + shift)⁻¹ (b_S − L_SR y_R),  x_R = y_R − L_RR⁻¹ L_RS x_S
// (four split triangular-solve pairs on R). The iterates are those of a full factorization of the
// same matrix; only the cost differs: O(#F) per iteration instead of a sparse factorization of 3#F.
class StripNewtonSystem : public NewtonSystem {
 public:
  // exactR = false: the block-Jacobi variant — L_RR replaced by its diagonal and L_RS by 0, so nothing
  // is factorized but the dense strip block (Σ₀ := L_SS); for a well-conditioned linear part (data
  // terms on most of the area, like the linear designs' CG) on meshes whose sparse factorization is
  // expensive. It preconditions CG only approximately (cgCap kStripJacobiCgIterations).
  StripNewtonSystem(const Problem& pb, std::vector<int> strip, bool exactR = true)
      : pb_(pb), S_(std::move(strip)), exactR_(exactR) {}

  // Factorizes L_RR (m and z) and forms Σ₀. Fails when L_RR is not positive definite.
  Status setup(MetricResult& res) {
    if (!exactR_) return setupJacobi(res);
    const int nF = pb_.nF_, nS = static_cast<int>(S_.size());
    loc_.assign(nF, -1);
    for (int a = 0; a < nS; ++a) loc_[S_[a]] = -2 - a;
    nR_ = 0;
    for (int t = 0; t < nF; ++t)
      if (loc_[t] == -1) loc_[t] = nR_++;
    R_.resize(nR_);
    for (int t = 0; t < nF; ++t)
      if (loc_[t] >= 0) R_[loc_[t]] = t;
    CpuTimer ta;
    split(pb_.Hm(), HmRR_, BmRS_, HmSS_);
    split(pb_.Hz(), HzRR_, BzRS_, HzSS_);
    res.time_assembly_s += ta.seconds();
    CpuTimer tf;
    const bool ok = lm_.compute(HmRR_).ok() && lz_.compute(HzRR_).ok();
    res.time_factor_s += tf.seconds();
    res.factorizations += 2;
    if (!ok) return Status::internal("metric: the linear part off the strip is not positive definite");
    CpuTimer ts;
    const Eigen::MatrixXd Sm = schur(lm_, BmRS_, HmSS_);
    const Eigen::MatrixXcd Sz = schur(lz_, BzRS_, HzSS_);
    res.time_solve_s += ts.seconds();
    // The real 3|S| form: m → (3a, 3b); α + iβ → [[α, −β], [β, α]] on (p, q).
    expand(Sm, Sz);
    if (!Sigma0_.allFinite()) return Status::internal("metric: the strip's Schur complement is not finite");
    return Status::success();
  }

  void assemble(const VecX& x, VecX& Jtr) override {
    pb_.linearGradient(x, Jtr);
    const int k = 3 * static_cast<int>(S_.size());
    NP_ = Eigen::MatrixXd::Zero(k, k);
    blocks_.clear();
    pb_.forEachTermBlock(x, [&](const NonlinearTerm& t, const Evaluated& ev, int nv, const Eigen::Matrix<double, 6, 6>& B,
                                const Eigen::Matrix<double, 6, 6>& Bp) {
      TermBlock tb;
      tb.nv = nv;
      for (int a = 0; a < nv; ++a) {
        const int face = t.faces[a / 3];
        tb.global[a] = 3 * face + a % 3;
        tb.local[a] = 3 * (-2 - loc_[face]) + a % 3;
        Jtr[tb.global[a]] += ev.grad[a] * ev.r;
      }
      tb.B = B;
      tb.Bp = Bp;
      for (int a = 0; a < nv; ++a)
        for (int b = 0; b < nv; ++b) NP_(tb.local[a], tb.local[b]) += Bp(a, b);
      blocks_.push_back(tb);
    });
  }
  void setShift(double shift) override { shift_ = shift; }
  VecX apply(const VecX& v, bool projected, bool shifted) const override {
    const int nF = pb_.nF_;
    VecX vm(nF);
    VecXC vz(nF);
    for (int t = 0; t < nF; ++t) {
      vm[t] = v[3 * t];
      vz[t] = {v[3 * t + 1], v[3 * t + 2]};
    }
    const VecX om = pb_.Hm() * vm;
    const VecXC oz = pb_.Hz() * vz;
    VecX out(3 * nF);
    for (int t = 0; t < nF; ++t) {
      out[3 * t] = om[t];
      out[3 * t + 1] = oz[t].real();
      out[3 * t + 2] = oz[t].imag();
    }
    for (const TermBlock& tb : blocks_) {
      const Eigen::Matrix<double, 6, 6>& B = projected ? tb.Bp : tb.B;
      for (int a = 0; a < tb.nv; ++a) {
        double sum = 0;
        for (int b = 0; b < tb.nv; ++b) sum += B(a, b) * v[tb.global[b]];
        out[tb.global[a]] += sum;
      }
    }
    if (shifted && shift_ != 0)
      for (int t : S_)
        for (int c = 0; c < 3; ++c) out[3 * t + c] += shift_ * v[3 * t + c];
    return out;
  }
  bool factor() override {
    Eigen::MatrixXd Sigma = Sigma0_ + NP_;
    Sigma.diagonal().array() += shift_;
    llt_.compute(Sigma);
    factorized_ = llt_.info() == Eigen::Success && llt_.matrixLLT().allFinite();
    return factorized_;
  }
  bool factorized() const override { return factorized_; }
  int cgCap() const override { return exactR_ ? kFrozenCgIterations : kStripJacobiCgIterations; }
  VecX precondition(const VecX& r) const override {
    const int nS = static_cast<int>(S_.size());
    if (!exactR_) {
      VecX out(r.size());
      for (int i = 0; i < 3 * pb_.nF_; ++i) out[i] = r[i] * invDiag_[i];
      VecX tS(3 * nS);
      for (int a = 0; a < nS; ++a) tS.segment<3>(3 * a) = r.segment<3>(3 * S_[a]);
      const VecX xS = llt_.solve(tS);
      for (int a = 0; a < nS; ++a) out.segment<3>(3 * S_[a]) = xS.segment<3>(3 * a);
      return out;
    }
    VecX bm(nR_);
    VecXC bz(nR_);
    for (int i = 0; i < nR_; ++i) {
      const int t = R_[i];
      bm[i] = r[3 * t];
      bz[i] = {r[3 * t + 1], r[3 * t + 2]};
    }
    const VecX ym = lm_.solve(bm);
    const VecXC yz = lz_.solve(bz);
    const VecX cm = BmRS_.transpose() * ym;   // L_SR y_R, m part
    const VecXC cz = BzRS_.adjoint() * yz;    // z part
    VecX tS(3 * nS);
    for (int a = 0; a < nS; ++a) {
      const int t = S_[a];
      tS[3 * a] = r[3 * t] - cm[a];
      tS[3 * a + 1] = r[3 * t + 1] - cz[a].real();
      tS[3 * a + 2] = r[3 * t + 2] - cz[a].imag();
    }
    const VecX xS = llt_.solve(tS);
    VecX xm(nS);
    VecXC xz(nS);
    for (int a = 0; a < nS; ++a) {
      xm[a] = xS[3 * a];
      xz[a] = {xS[3 * a + 1], xS[3 * a + 2]};
    }
    const VecX wm = lm_.solve(VecX(BmRS_ * xm));
    const VecXC wz = lz_.solve(VecXC(BzRS_ * xz));
    VecX out(r.size());
    for (int i = 0; i < nR_; ++i) {
      const int t = R_[i];
      out[3 * t] = ym[i] - wm[i];
      out[3 * t + 1] = yz[i].real() - wz[i].real();
      out[3 * t + 2] = yz[i].imag() - wz[i].imag();
    }
    for (int a = 0; a < nS; ++a) out.segment<3>(3 * S_[a]) = xS.segment<3>(3 * a);
    return out;
  }
  bool cheapFactor() const override { return true; }

  int stripFaces() const { return static_cast<int>(S_.size()); }

 private:
  Status setupJacobi(MetricResult& res) {
    CpuTimer ta;
    const int nF = pb_.nF_, nS = static_cast<int>(S_.size());
    loc_.assign(nF, -1);
    for (int a = 0; a < nS; ++a) loc_[S_[a]] = -2 - a;
    invDiag_.resize(3 * nF);
    for (int t = 0; t < nF; ++t) {
      const double dm = pb_.Hm().coeff(t, t), dz = pb_.Hz().coeff(t, t).real();
      if (!(dm > 0) || !(dz > 0)) return Status::internal("metric: linear part has a zero diagonal");
      invDiag_[3 * t] = 1 / dm;
      invDiag_[3 * t + 1] = invDiag_[3 * t + 2] = 1 / dz;
    }
    Eigen::MatrixXd Sm = Eigen::MatrixXd::Zero(nS, nS);
    Eigen::MatrixXcd Sz = Eigen::MatrixXcd::Zero(nS, nS);
    for (int b = 0; b < nS; ++b) {
      for (SpMat::InnerIterator it(pb_.Hm(), S_[b]); it; ++it)
        if (loc_[it.row()] < -1) Sm(-2 - loc_[it.row()], b) = it.value();
      for (SpMatC::InnerIterator it(pb_.Hz(), S_[b]); it; ++it)
        if (loc_[it.row()] < -1) Sz(-2 - loc_[it.row()], b) = it.value();
    }
    expand(Sm, Sz);
    res.time_assembly_s += ta.seconds();
    return Status::success();
  }
  void expand(const Eigen::MatrixXd& Sm, const Eigen::MatrixXcd& Sz) {
    const int nS = static_cast<int>(S_.size());
    Sigma0_ = Eigen::MatrixXd::Zero(3 * nS, 3 * nS);
    for (int b = 0; b < nS; ++b)
      for (int a = 0; a < nS; ++a) {
        Sigma0_(3 * a, 3 * b) = Sm(a, b);
        const double al = Sz(a, b).real(), be = Sz(a, b).imag();
        Sigma0_(3 * a + 1, 3 * b + 1) = al;
        Sigma0_(3 * a + 2, 3 * b + 2) = al;
        Sigma0_(3 * a + 2, 3 * b + 1) = be;
        Sigma0_(3 * a + 1, 3 * b + 2) = -be;
      }
  }

  struct TermBlock {
    int nv = 0;
    int global[6], local[6];
    Eigen::Matrix<double, 6, 6> B, Bp;
  };
  // A (#F × #F, both triangles stored) → A_RR (sparse), A_RS (sparse #R × |S|), A_SS (dense).
  template <typename Scalar>
  void split(const Eigen::SparseMatrix<Scalar>& A, Eigen::SparseMatrix<Scalar>& RR, Eigen::SparseMatrix<Scalar>& RS,
             Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& SS) const {
    const int nS = static_cast<int>(S_.size());
    std::vector<Eigen::Triplet<Scalar>> tRR, tRS;
    tRR.reserve(A.nonZeros());
    SS = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(nS, nS);
    for (int j = 0; j < A.outerSize(); ++j)
      for (typename Eigen::SparseMatrix<Scalar>::InnerIterator it(A, j); it; ++it) {
        const int li = loc_[it.row()], lj = loc_[j];
        if (li >= 0 && lj >= 0) tRR.emplace_back(li, lj, it.value());
        else if (li >= 0) tRS.emplace_back(li, -2 - lj, it.value());
        else if (lj < 0) SS(-2 - li, -2 - lj) = it.value();
      }
    RR.resize(nR_, nR_);
    RR.setFromTriplets(tRR.begin(), tRR.end());
    RS.resize(nR_, nS);
    RS.setFromTriplets(tRS.begin(), tRS.end());
  }
  // Σ₀ = A_SS − A_RSᴴ A_RR⁻¹ A_RS, the columns of A_RS that are not zero solved in blocks.
  template <typename Scalar>
  static Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> schur(
      const SupernodalCholesky<Scalar>& L, const Eigen::SparseMatrix<Scalar>& RS,
      const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& SS) {
    using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
    Dense out = SS;
    std::vector<int> cols;
    for (int j = 0; j < RS.outerSize(); ++j)
      if (RS.outerIndexPtr()[j + 1] > RS.outerIndexPtr()[j]) cols.push_back(j);
    constexpr int kBlock = 32;  // right-hand sides per multi-column solve
    const Eigen::SparseMatrix<Scalar> RSt = RS.adjoint();
    for (size_t c0 = 0; c0 < cols.size(); c0 += kBlock) {
      const int nc = static_cast<int>(std::min<size_t>(kBlock, cols.size() - c0));
      Dense B = Dense::Zero(RS.rows(), nc);
      for (int c = 0; c < nc; ++c)
        for (typename Eigen::SparseMatrix<Scalar>::InnerIterator it(RS, cols[c0 + c]); it; ++it) B(it.row(), c) = it.value();
      const Dense X = L.solveMany(B);
      const Dense P = RSt * X;  // |S| × nc
      for (int c = 0; c < nc; ++c) out.col(cols[c0 + c]) -= P.col(c);
    }
    // Hermitian up to rounding: symmetrize.
    const Dense sym = 0.5 * (out + out.adjoint());
    return sym;
  }

  const Problem& pb_;
  std::vector<int> S_, R_, loc_;  // loc_[t] = index in R (≥ 0) or −2 − index in S
  int nR_ = 0;
  SpMat HmRR_, BmRS_;
  SpMatC HzRR_, BzRS_;
  Eigen::MatrixXd HmSS_;
  Eigen::MatrixXcd HzSS_;
  SupernodalCholesky<double> lm_;
  SupernodalCholesky<Complex> lz_;
  Eigen::MatrixXd Sigma0_, NP_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  std::vector<TermBlock> blocks_;
  VecX invDiag_;  // block-Jacobi variant: 1 / diagonal of the linear part
  bool exactR_ = true;
  double shift_ = 0;
  bool factorized_ = false;
};

}  // namespace

MetricResult optimizeMetric(const Mesh& mesh, const Geometry& geometry, const MetricConstraints& constraints,
                            const MetricOptions& options, const ProgressCallback& progress, const Metric* warmStart) {
  MetricResult res;
  Timer timer;
  try {
    const int nF = static_cast<int>(mesh.n_faces());
    if (static_cast<int>(geometry.area.size()) != nF) {
      res.status = Status::invalid("metric: geometry does not match the mesh");
      return res;
    }
    if (options.max_iterations < 0 || options.cg_max_iterations < 1 || !(options.cg_tolerance > 0) || !(options.energy_tol >= 0) || !(options.gradient_tol >= 0) ||
        !(options.initial_damping >= 0) || options.max_line_search < 0) {
      res.status = Status::invalid("metric: options out of range");
      return res;
    }
    Problem pb(mesh, geometry, constraints);
    CpuTimer tb;
    const Status bs = pb.build();
    res.time_build_s = tb.seconds();
    if (Status s = bs; !s.ok()) {
      res.status = s;
      return res;
    }
    VecX x = VecX::Zero(3 * nF);
    if (warmStart) {
      if (static_cast<int>(warmStart->logG.size()) != nF) {
        res.status = Status::invalid("metric: warm start has " + std::to_string(warmStart->logG.size()) +
                                     " faces, mesh has " + std::to_string(nF));
        return res;
      }
      for (int t = 0; t < nF; ++t) {
        if (!warmStart->logG[t].allFinite()) {
          res.status = Status::invalid("metric: warm start is not finite on face " + std::to_string(t));
          return res;
        }
        x.segment<3>(3 * t) = toMpq(warmStart->logG[t]);
      }
    }
    auto finish = [&](const VecX& xb) {
      res.metric.logG.resize(nF);
      for (int t = 0; t < nF; ++t) res.metric.logG[t] = faceLog(xb, t);
      double parts[kGroups];
      res.energy_final = pb.energy(xb, parts);
      res.energy_smoothness = parts[kSmooth] + parts[kGauge];
      res.energy_scale = parts[kScale];
      res.energy_direction = parts[kDirection];
      res.energy_curve = parts[kCurve];
      diagnostics(constraints, xb, res);
      VecX g;
      pb.gradientHalf(xb, g);
      res.gradient_final = 2 * g.norm();
      res.time_s = timer.seconds();
    };

    double E = pb.energy(x);
    if (!std::isfinite(E)) {
      res.status = Status::invalid("metric: energy is not finite at the start (constraints out of range)");
      return res;
    }
    res.energy_initial = E;
    {
      VecX g;
      pb.gradientHalf(x, g);
      res.gradient_initial = 2 * g.norm();
    }
    res.energy_history.push_back(E);
    if (reportProgress(progress, "metric", 0, "iteration 0, energy " + sci(E))) {
      finish(x);
      res.status = Status::cancelled();
      return res;
    }

    VecX Jtr;
    // The Newton system (chosen after the start, below): the full sparse one or the strip one.
    std::unique_ptr<NewtonSystem> sys;
    auto factor = [&]() {
      CpuTimer tf;
      const bool ok = sys->factor();
      res.time_factor_s += tf.seconds();
      if (sys->cheapFactor()) ++res.strip_factorizations;
      else ++res.factorizations;
      return ok;
    };

    // Truncated preconditioned CG (Steihaug) on Newton's system M dx = −g, M = H + μ·diag: the
    // preconditioner is the factorization of the projected matrix (positive definite; the current one
    // or one of an earlier iteration). It stops at ‖M dx + g‖ ≤ kInexactTol ‖g‖ (an inexact Newton
    // step with forcing term 1e-3, Dembo–Eisenstat–Steihaug), or on negative curvature pᵀMp ≤ 0 of
    // the (possibly indefinite) Newton matrix, returning the iterate so far — or, at the first
    // iteration, the preconditioned gradient step, i.e. the projected-Newton step. Every CG iterate is
    // a descent direction (gᵀdx < 0), and the line search keeps E monotone.
    // Returns 2 when converged, 1 when truncated (negative curvature), 0 when the cap was reached.
    // The cap is kFrozenCgIterations (see there). projected: CG on Mp = Hproj + μ·diag instead.
    auto truncatedPcg = [&](bool projectedSystem, const VecX& g, VecX& dx, MetricResult& r) {
      const int cap = sys->cgCap();
      CpuTimer tsv;
      int outcome = 0;
      dx = VecX::Zero(g.size());
      VecX res_ = -g, z = sys->precondition(res_), p = z;
      double rz = res_.dot(z);
      const double target = kInexactTol * g.norm();
      for (int k = 0; k < cap; ++k) {
        const VecX Mp = sys->apply(p, projectedSystem, true);
        const double pMp = p.dot(Mp);
        if (!(pMp > 0)) {
          if (k == 0) dx = p;
          outcome = 1;
          break;
        }
        const double a = rz / pMp;
        dx += a * p;
        res_ -= a * Mp;
        ++r.cg_iterations;
        if (res_.norm() <= target) {
          outcome = 2;
          break;
        }
        z = sys->precondition(res_);
        const double rzNew = res_.dot(z);
        p = z + (rzNew / rz) * p;
        rz = rzNew;
      }
      r.time_solve_s += tsv.seconds();
      return dx.allFinite() ? outcome : 0;
    };

    res.linear = !pb.hasNonlinear();
    if (res.linear && options.max_iterations >= 1) {
      // Linear least squares: x = (AᵀA)⁻¹ Aᵀb, split into the m and z = p + iq systems (above).
      const SplitSystem S{pb.Hm(), pb.Hz(), pb.bmRhs(), pb.bzRhs()};
      // Faces carrying a data term (scale or double constraint) with their targets in (m, p, q).
      std::vector<char> hasData(nF, 0);
      VecX targets = VecX::Zero(3 * nF);
      double dataArea = 0;
      for (const auto& sc : constraints.scales) {
        targets.segment<3>(3 * sc.face) = Vec3d(-2 * std::log(sc.s), 0, 0);
        hasData[sc.face] = 1;
      }
      for (const auto& d : constraints.doubles) {
        targets.segment<3>(3 * d.face) = toMpq(d.logG);
        hasData[d.face] = 1;
      }
      for (int t = 0; t < nF; ++t)
        if (hasData[t]) dataArea += geometry.area[t];
      VecX xs = x;
      bool useCG = false;
      switch (options.linear_solver) {
        case MetricLinearSolver::Direct: useCG = false; break;
        case MetricLinearSolver::ConjugateGradient: useCG = true; break;
        case MetricLinearSolver::Auto:
          useCG = nF > kDirectMaxFaces && dataArea >= kConjugateGradientMinDataArea * geometry.totalArea;
          break;
      }
      double ref = 0;
      if (useCG) {
        // Reference residual at the start, then the CG guess: the start (warm start) or, without one,
        // the data targets themselves (the solution is their smoothed version, so the remaining error
        // is high-frequency, which Jacobi-preconditioned CG removes fastest).
        // ‖∇E(start)‖/2 = ‖AᵀA x_start − Aᵀb‖: the reference of the gradient test.
        {
          CpuTimer ta;
          VecX Jtr0;
          pb.linearGradient(x, Jtr0);
          ref = Jtr0.norm();
          res.time_assembly_s += ta.seconds();
        }
        if (!warmStart)
          for (int t = 0; t < nF; ++t)
            if (hasData[t]) xs.segment<3>(3 * t) = targets.segment<3>(3 * t);
      }
      bool solved = solveSplit(S, useCG, options.cg_tolerance * ref, options.cg_max_iterations, xs, res);
      if (!solved && useCG) {  // CG hit its cap (ill-conditioned design): factorize instead
        xs = x;
        res.cg_fallback = true;
        solved = solveSplit(S, false, 0, 0, xs, res);
      }
      if (!solved) {
        res.status = Status::internal("metric: linear solve failed (normal equations not positive definite or non-finite)");
        return res;
      }
      CpuTimer te;
      const double En = pb.energy(xs);
      res.time_energy_s += te.seconds();
      if (En <= E) {
        x = xs;
        E = En;
      }
      res.iterations = 1;
      res.converged = true;
      res.energy_history.push_back(E);
      reportProgress(progress, "metric", 1, "iteration 1, energy " + sci(E) + " (linear)");
      finish(x);
      res.status = Status::success();
      return res;
    }

    // The Newton system: the strip one (constant part factorized once, or its block-Jacobi variant)
    // when the nonlinear terms' faces are few (see MetricNewtonSolver), else the full one.
    const std::vector<int> strip = pb.nonlinearFaces();
    const int nS = static_cast<int>(strip.size());
    bool useStrip = false, jacobi = false;
    {
      double dataArea = 0;
      std::vector<char> hasData(nF, 0);
      for (const auto& sc : constraints.scales) hasData[sc.face] = 1;
      for (const auto& d : constraints.doubles) hasData[d.face] = 1;
      for (int t = 0; t < nF; ++t)
        if (hasData[t]) dataArea += geometry.area[t];
      const bool wellConditioned = dataArea >= kConjugateGradientMinDataArea * geometry.totalArea;
      switch (options.newton_solver) {
        case MetricNewtonSolver::Full: break;
        case MetricNewtonSolver::Strip: useStrip = 3 * nS <= kStripMaxUnknownsForced; break;
        case MetricNewtonSolver::StripJacobi: useStrip = jacobi = 3 * nS <= kStripMaxUnknownsForced; break;
        case MetricNewtonSolver::Auto:
          jacobi = nF > kDirectMaxFaces && wellConditioned;
          useStrip = 3 * nS <= (jacobi ? kStripMaxUnknowns : kStripExactMaxUnknowns) && nS * kStripMinFaceRatio <= nF;
          jacobi = jacobi && useStrip;
          break;
      }
      if (!pb.hasNonlinear()) useStrip = jacobi = false;
    }

    // Starting guess for designs with nonlinear terms (without it Newton has to carry the sizes of the
    // constraints, ln dᵀgd ≈ 5..15 for curvature-sized faces, from x = 0 through the stiff curve terms,
    // whose 1/h_n weights then make it crawl: bunny with curvature + features stopped after 50
    // iterations at S_δ = 2770 %). Two exact sub-solves of the split linear part:
    //  1. z = p + iq from the linear part alone (scales, doubles, smoothness, gauge);
    //  2. m given that z: with z fixed, ln dᵀe^𝔤d = m + φ(z), φ(z) = ln dᵀe^Z d, so the curve terms are
    //     exactly linear in m (constant coefficients ±1/h_n, ±1, targets shifted by φ); single lengths
    //     use P linearized at its zero (P ≈ ½ (m + φ + 2 ln l), LengthPenalty::Log's residual exactly, weight ¼ w_d|t|/|D|), angles do not
    //     depend on m. The m system is Hm plus these constant terms.
    // Only the start changes, never the energy; kept only when it lowers E.
    if (!warmStart && options.max_iterations >= 1) {
      CpuTimer ta;
      const ConstraintAreas areas = constraintAreas(constraints, geometry.area);
      const double areaD = areas.d, areaC = areas.c;
      res.time_assembly_s += ta.seconds();
      VecXC z;
      bool okz = false;
      if (jacobi) {  // block-Jacobi CG (strip exact), no sparse factorization
        CpuTimer ts;
        okz = stripBlockCg(pb.Hz(), pb.bzRhs(), strip, z, res);
        res.time_solve_s += ts.seconds();
      } else {
        CpuTimer tf;
        SupernodalCholesky<Complex> lz;
        okz = lz.compute(pb.Hz()).ok();
        res.time_factor_s += tf.seconds();
        ++res.factorizations;
        if (okz) {
          CpuTimer ts;
          z = lz.solve(pb.bzRhs());
          res.time_solve_s += ts.seconds();
        }
      }
      if (okz && z.allFinite()) {
        CpuTimer tb;
        // φ_t(u) = ln uᵀ e^{Z_t} u (m = 0).
        auto phi = [&](int t, const Vec2& u) {
          return std::log(sym2::quadFormExp(fromMpq(Vec3d(0, z[t].real(), z[t].imag())), u, u).value);
        };
        std::vector<Triplet> trip;
        VecX bm = pb.bmRhs();
        for (const auto& l : constraints.lengths) {
          const double w = 0.25 * constraints.w_d * geometry.area[l.face] / areaD;
          trip.emplace_back(l.face, l.face, w);
          bm[l.face] += w * (-2 * std::log(l.l) - phi(l.face, l.d));
        }
        auto addPair = [&](int a, int b, double w, double ra) {  // w (m_a − m_b − ra)²
          trip.emplace_back(a, a, w);
          trip.emplace_back(b, b, w);
          trip.emplace_back(a, b, -w);
          trip.emplace_back(b, a, -w);
          bm[a] += w * ra;
          bm[b] -= w * ra;
        };
        for (const auto& c : constraints.curves) {
          if (c.faceN >= 0) {  // w [(m_n + φ_n − m_t − φ_t)/h − 2r]² = w/h² (m_n − m_t − (2rh − φ_n + φ_t))²
            const double fn = phi(c.faceN, rotation(transportAngle(mesh, geometry.thetaBar, c.edgeN, c.face)) * c.d);
            addPair(c.faceN, c.face, constraints.w_c * geometry.area[c.face] / areaC / (c.hN * c.hN),
                    2 * c.r * c.hN - fn + phi(c.face, c.d));
          }
          if (c.faceAcross >= 0) {  // w (m_t + φ_t − m_x − φ_x)²
            const double fx = phi(c.faceAcross, rotation(transportAngle(mesh, geometry.thetaBar, c.edgeAcross, c.face)) * c.d);
            addPair(c.face, c.faceAcross, constraints.w_c * 0.5 * (geometry.area[c.face] + geometry.area[c.faceAcross]) / areaC,
                    fx - phi(c.face, c.d));
          }
        }
        SpMat D(nF, nF);
        D.setFromTriplets(trip.begin(), trip.end());
        const SpMat Hm = pb.Hm() + D;
        res.time_assembly_s += tb.seconds();
        VecX m;
        bool okm = false;
        if (jacobi) {
          CpuTimer ts;
          okm = stripBlockCg(Hm, bm, strip, m, res);
          res.time_solve_s += ts.seconds();
        } else {
          CpuTimer tf2;
          SupernodalCholesky<double> lm;
          okm = lm.compute(Hm).ok();
          res.time_factor_s += tf2.seconds();
          ++res.factorizations;
          if (okm) {
            CpuTimer ts;
            m = lm.solve(bm);
            res.time_solve_s += ts.seconds();
          }
        }
        if (okm) {
          VecX xs(3 * nF);
          for (int t = 0; t < nF; ++t) xs.segment<3>(3 * t) = Vec3d(m[t], z[t].real(), z[t].imag());
          CpuTimer te;
          const double Es = xs.allFinite() ? pb.energy(xs) : kNaN;
          res.time_energy_s += te.seconds();
          if (std::isfinite(Es) && Es < E) {
            x = xs;
            E = Es;
            res.start_from_linearized = true;
          }
        }
      }
    }

    if (useStrip) {
      auto strip3 = std::make_unique<StripNewtonSystem>(pb, strip, !jacobi);
      const Status st = strip3->setup(res);
      if (st.ok()) {
        res.strip = true;
        res.strip_jacobi = jacobi;
        res.strip_faces = nS;
        sys = std::move(strip3);
      }
    }
    if (!sys) sys = std::make_unique<FullNewtonSystem>(pb);
    const bool incrementalLineSearch = options.newton_solver != MetricNewtonSolver::Full;
    double mu = options.initial_damping;
    int frozenFails = 0, frozenSkipUntil = 0;  // consecutive failed tries of an earlier factorization
    double g0 = -1, relDec = std::numeric_limits<double>::infinity();
    std::string why = "iteration limit reached";
    for (int it = 1; it <= options.max_iterations; ++it) {
      {
        CpuTimer ta;
        sys->assemble(x, Jtr);
        res.time_assembly_s += ta.seconds();
      }
      const double gradNorm = 2 * Jtr.norm();  // ∇E = 2 Jᵀr
      if (!std::isfinite(gradNorm)) {
        why = "non-finite gradient";
        break;
      }
      // The reference of the gradient test is ‖∇E‖ at the caller's start (options.gradient_tol), not at
      // the linearized start, whose small gradient would tighten the test by its own improvement.
      if (g0 < 0) g0 = std::max(gradNorm, res.gradient_initial);
      if (E <= kEnergyFloor * std::max(1.0, res.energy_initial) || gradNorm == 0 ||
          (relDec < options.energy_tol && gradNorm <= options.gradient_tol * g0)) {
        res.converged = true;
        break;
      }
      bool accepted = false;
      double En = E, pred = 0;
      VecX xn;
      for (int tries = 0; tries < 12 && !accepted; ++tries) {
        // M = H + μ·diag and Mp = Hproj + μ·diag (full system: in place on the fixed pattern).
        {
          CpuTimer ta;
          sys->setShift(mu * pb.meanDiag_);
          res.time_assembly_s += ta.seconds();
        }
        VecX dx;
        // Newton–CG on Newton's matrix, preconditioned by the last factorization of the projected
        // matrix; a fresh one (of this iteration's projected matrix) when that does not converge
        // within the cap. Where Newton's matrix has negative curvature along the CG direction (the
        // energy is not convex there: ln dᵀe^𝔤d of the curve and length terms), the step is instead
        // the projected Newton step, (Hproj + μ)⁻¹(−∇E/2) by the same preconditioned CG (positive
        // definite, so it converges): a truncated Newton–CG iterate there is a poor direction (bunny,
        // rockerarm and camelhead with curvature + features crept for 50 iterations on such steps),
        // while the projected step is a full descent step of a convex model.
        bool fresh = false, projected = false;
        // The earlier factorization is tried first unless it failed (reached the CG cap) at its last
        // two tries: then only every kFrozenProbeInterval-th iteration probes it again (see there).
        // A cheap (strip) factorization is always made fresh.
        const bool probe = !sys->cheapFactor() && sys->factorized() && (tries > 0 || it >= frozenSkipUntil);
        const int cgBeforeProbe = res.cg_iterations;
        int outcome = probe ? truncatedPcg(false, Jtr, dx, res) : 0;
        if (probe && outcome == 0) res.cg_iterations_discarded += res.cg_iterations - cgBeforeProbe;
        if (probe && tries == 0) {
          if (outcome != 0) frozenFails = 0;
          else if (++frozenFails >= 2) frozenSkipUntil = it + kFrozenProbeInterval;
        }
        if (outcome == 0) {
          if (!factor()) {
            mu = std::max(10 * mu, 1e-12);
            continue;
          }
          fresh = true;
          outcome = truncatedPcg(false, Jtr, dx, res);
        }
        if (outcome == 1) {
          projected = true;
          // With an earlier iteration's factorization CG may reach its cap; its iterate on the positive
          // definite Mp is still a descent direction (an inexact projected step), and keeping it
          // instead of refactorizing cost fewer factorizations for a few more iterations (rockerarm,
          // curvature + features + boundary: 34 iterations and 13 factorizations against 29 and 29,
          // 8.9 s CPU against 10.2 s; camelhead 15 and 7 against 13 and 11). pᵀMp ≤ 0 (only by
          // rounding: Mp is positive definite) refactorizes; a non-finite iterate raises μ below.
          outcome = truncatedPcg(true, Jtr, dx, res);
          if (outcome == 1 && !fresh) {
            if (!factor()) {
              mu = std::max(10 * mu, 1e-12);
              continue;
            }
            truncatedPcg(true, Jtr, dx, res);  // converges: the factorization is of Mp itself
          }
        }
        if (!dx.allFinite()) {
          mu = std::max(10 * mu, 1e-12);
          continue;
        }
        pred = -Jtr.dot(dx);  // first-order predicted decrease / 2
        // The model the step came from: Newton's, or the projected one for a projected step.
        const double dHd = dx.dot(sys->apply(dx, projected, false));
        double alpha = 1;
        CpuTimer te;
        // Line energies (Problem::line) in the new solvers; the full solver (the old path) evaluates E
        // afresh at each trial point.
        Problem::Line line;
        if (incrementalLineSearch) line = pb.line(x, dx);
        for (int ls = 0; ls <= options.max_line_search; ++ls, alpha *= 0.5) {
          En = incrementalLineSearch ? pb.energyOnLine(line, alpha) : pb.energy(x + alpha * dx);
          if (std::isfinite(En) && En <= E) {
            accepted = true;
            xn = x + alpha * dx;
            break;
          }
        }
        // A full projected step that was accepted is tried doubled while that lowers E further
        // (kProjectedExtrapolations, see there); the damping update below judges the full step.
        const double Efull = En;
        double stretch = 1;
        if (accepted && projected && alpha == 1 && options.extrapolate_projected && !constraints.lengths.empty()) {
          for (int k = 0; k < kProjectedExtrapolations; ++k) {
            const double a2 = 2 * stretch;
            const double E2 = incrementalLineSearch ? pb.energyOnLine(line, a2) : pb.energy(x + a2 * dx);
            if (!(std::isfinite(E2) && E2 < En)) break;
            stretch = a2;
            En = E2;
          }
          if (stretch > 1) xn = x + stretch * dx;
        }
        res.time_energy_s += te.seconds();
        if (!accepted) mu = std::max(10 * mu, 1e-12);
        else {
          // Levenberg–Marquardt gain ratio: actual decrease over the Newton model's,
          // E(x + h) ≈ E + 2 hᵀJᵀr + hᵀHh for h = α dx (H = ½∇²E). A poor model (or a shortened step)
          // raises the damping, a good full step lowers it.
          const double model = 2 * alpha * pred - alpha * alpha * dHd;
          const double rho = model > 0 ? (E - Efull) / model : 0;
          if (alpha == 1 && rho > 0.75) mu = mu / 3;
          else if (alpha < 1 || rho < 0.25) mu = std::max(4 * mu, 1e-8);
        }
      }
      if (!accepted) {
        // No decrease possible: at a minimum to rounding if the predicted decrease is negligible.
        if (pred <= options.energy_tol * E || gradNorm <= options.gradient_tol * g0) res.converged = true;
        else why = "line search found no decrease";
        break;
      }
      relDec = (E - En) / std::max(E, std::numeric_limits<double>::min());
      x = xn;
      E = En;
      res.iterations = it;
      res.energy_history.push_back(E);
      if (reportProgress(progress, "metric", double(it) / options.max_iterations,
                         "iteration " + std::to_string(it) + ", energy " + sci(E))) {
        finish(x);
        res.status = Status::cancelled();
        return res;
      }
      // A step that cannot decrease E further by more than the tolerance even when taken in full.
      if (relDec < options.energy_tol && pred <= options.energy_tol * std::max(E, 1e-300)) {
        res.converged = true;
        break;
      }
    }
    finish(x);
    res.status = res.converged ? Status::success()
                               : Status{StatusCode::NotConverged, "metric: not converged after " +
                                                                      std::to_string(res.iterations) +
                                                                      " iterations (" + why + "), energy " + sci(E)};
  } catch (const std::exception& e) {
    res.status = Status::internal(std::string("metric: ") + e.what());
  }
  return res;
}

}  // namespace mf
