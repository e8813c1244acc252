// optimizeMetric: Gauss–Newton / Levenberg–Marquardt in log space (paper Sec. 3.3); see the header
// for the energy.
#include "core/metric/optimize_metric.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/common/timer.h"
#include "core/metric/sym2.h"

namespace mf {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;
using VecX = Eigen::VectorXd;
using Vec3d = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Energy at which the residuals are at rounding level of the log-metric (|r| ~ 1e-14): stop.
constexpr double kEnergyFloor = 1e-28;
// Unknowns per face: (m, p, q) of 𝔤 = m I + [[p, q], [q, −p]] (sym2.h). Transport leaves m alone and
// rotates (p, q), so in these coordinates the linear terms never couple the trace with the
// anisotropy: the normal equations of a linear design split into two independent blocks, which the
// fill-reducing ordering sees (a third of the factorization cost of the coupled (a, b, c) form).
Vec3d toMpq(const Mat2& S) { return {0.5 * (S(0, 0) + S(1, 1)), 0.5 * (S(0, 0) - S(1, 1)), 0.5 * (S(0, 1) + S(1, 0))}; }
Mat2 fromMpq(const Vec3d& y) { return sym2::fromAbc(y[0] + y[1], y[2], y[0] - y[1]); }
// ∂/∂(m, p, q) from ∂/∂(a, b, c): a = m + p, b = q, c = m − p.
Vec3d gradToMpq(const Vec3d& g) { return {g[0] + g[2], g[0] - g[2], g[1]}; }

// Frobenius norm of a symmetric matrix: ‖𝔤‖² = 2m² + 2p² + 2q², so every row is weighted √2.
const Vec3d kFrob(std::sqrt(2.0), std::sqrt(2.0), std::sqrt(2.0));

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

// Linear residuals r = A x − b, assembled once.
struct LinearPart {
  std::vector<Triplet> A;
  std::vector<double> b;
  std::vector<int> group;
  int rows = 0;
  void addRow(const std::vector<std::pair<int, double>>& entries, double rhs, int g) {
    for (const auto& [col, v] : entries)
      if (v != 0) A.emplace_back(rows, col, v);
    b.push_back(rhs);
    group.push_back(g);
    ++rows;
  }
};

// A nonlinear residual: one of the P terms or a curve term.
struct NonlinearTerm {
  enum Kind { Length, Angle, CurveRate, CurveContinuity } kind;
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

  // Gauss–Newton system at x: H = JᵀJ (pattern fixed), rhs = Jᵀ r.
  void normalEquations(const VecX& x, SpMat& H, VecX& Jtr) const;

  int nF_ = 0;
  double meanDiag_ = 1;

 private:
  const Mesh& mesh_;
  const Geometry& geo_;
  const MetricConstraints& mc_;
  LinearPart lin_;
  SpMat A_;
  VecX b_;
  SpMat Hlin_;
  std::vector<NonlinearTerm> nl_;

  double transport(int e, int from) const { return transportAngle(mesh_, geo_.thetaBar, e, from); }
  double lnQ(const VecX& x, int t, const Vec2& u, Vec3d* grad) const {
    const sym2::QuadFormGrad q = sym2::quadFormExp(faceLog(x, t), u, u);
    if (grad) *grad = q.grad / q.value;
    return std::log(q.value);
  }
};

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

  // --- E_s, covariant part: per non-cut interior edge ---
  for (int e = 0; e < nE; ++e) {
    const auto eh = mesh_.edge_handle(e);
    if (mesh_.is_boundary(eh) || mc_.cut[e] || lambda == 0) continue;
    const int i = mesh_.face_handle(mesh_.halfedge_handle(eh, 0)).idx();
    const int j = mesh_.face_handle(mesh_.halfedge_handle(eh, 1)).idx();
    const double w = std::sqrt(lambda * 0.5 * (geo_.area[i] + geo_.area[j]) / areaM);
    const Mat3 T = transportMatrix(transport(e, i));
    for (int k = 0; k < 3; ++k) {
      std::vector<std::pair<int, double>> row{{3 * i + k, w * kFrob[k]}};
      for (int l = 0; l < 3; ++l) row.push_back({3 * j + l, -w * kFrob[k] * T(k, l)});
      lin_.addRow(row, 0, kSmooth);
    }
  }
  // --- E_s, Laplacian part: per face over non-cut neighbours ---
  if (lambda < 1) {
    for (int t = 0; t < nF_; ++t) {
      const double w = std::sqrt((1 - lambda) * geo_.area[t] / areaM);
      std::vector<std::pair<int, Mat3>> nbrs;
      for (auto h : mesh_.fh_range(mesh_.face_handle(t))) {
        const int e = mesh_.edge_handle(h).idx();
        const auto of = mesh_.opposite_face_handle(h);
        if (!of.is_valid() || mc_.cut[e]) continue;
        nbrs.push_back({of.idx(), transportMatrix(transport(e, t))});
      }
      if (nbrs.empty()) continue;
      for (int k = 0; k < 3; ++k) {
        std::vector<std::pair<int, double>> row{{3 * t + k, w * kFrob[k] * nbrs.size()}};
        for (const auto& [j, T] : nbrs)
          for (int l = 0; l < 3; ++l) row.push_back({3 * j + l, -w * kFrob[k] * T(k, l)});
        lin_.addRow(row, 0, kSmooth);
      }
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
    for (int k = 0; k < 3; ++k) lin_.addRow({{3 * s.face + k, w * kFrob[k]}}, w * kFrob[k] * target[k], kScale);
  }
  // --- E_Sd∪Ad: |D| over faces with doubles, lengths, angles ---
  double areaD = 0;
  {
    std::vector<char> seen(nF_, 0);
    auto mark = [&](int t) {
      if (!seen[t]) areaD += geo_.area[t];
      seen[t] = 1;
    };
    for (const auto& d : mc_.doubles) {
      if (!faceOk(d.face) || !d.logG.allFinite()) return Status::invalid("metric: bad double constraint " + d.source);
      mark(d.face);
    }
    for (const auto& l : mc_.lengths) {
      if (!faceOk(l.face) || !(l.l > 0) || !std::isfinite(l.l) || !l.d.allFinite())
        return Status::invalid("metric: bad length constraint " + l.source);
      mark(l.face);
    }
    for (const auto& a : mc_.angles) {
      if (!faceOk(a.face) || !a.d1.allFinite() || !a.d2.allFinite() || (a.d1 + a.d2).norm() < 1e-9 || !(std::abs(a.cosAngle) < 1))
        return Status::invalid("metric: bad angle constraint " + a.source);
      mark(a.face);
    }
  }
  for (const auto& d : mc_.doubles) {
    const double w = std::sqrt(mc_.w_d * geo_.area[d.face] / areaD);
    const Vec3d target = toMpq(d.logG);
    for (int k = 0; k < 3; ++k) lin_.addRow({{3 * d.face + k, w * kFrob[k]}}, w * kFrob[k] * target[k], kDirection);
  }
  for (size_t i = 0; i < mc_.lengths.size(); ++i) {
    const int t = mc_.lengths[i].face;
    nl_.push_back({NonlinearTerm::Length, static_cast<int>(i), {t, -1}, std::sqrt(mc_.w_d * geo_.area[t] / areaD), kDirection});
  }
  for (size_t i = 0; i < mc_.angles.size(); ++i) {
    const int t = mc_.angles[i].face;
    nl_.push_back({NonlinearTerm::Angle, static_cast<int>(i), {t, -1}, std::sqrt(mc_.w_d * geo_.area[t] / areaD), kDirection});
  }
  // --- E_Ac ---
  double areaC = 0;
  {
    std::vector<char> seen(nF_, 0);
    for (const auto& c : mc_.curves) {
      if (!faceOk(c.face) || !c.d.allFinite() || !c.n.allFinite() || !std::isfinite(c.r) ||
          (c.faceN >= 0 && (!faceOk(c.faceN) || !(c.hN > 0))) || (c.faceAcross >= 0 && !faceOk(c.faceAcross)))
        return Status::invalid("metric: bad curve constraint " + c.source);
      if (!seen[c.face]) areaC += geo_.area[c.face];
      seen[c.face] = 1;
    }
  }
  for (size_t i = 0; i < mc_.curves.size(); ++i) {
    const CurveConstraint& c = mc_.curves[i];
    if (c.faceN >= 0)
      nl_.push_back({NonlinearTerm::CurveRate, static_cast<int>(i), {c.face, c.faceN},
                     std::sqrt(mc_.w_c * geo_.area[c.face] / areaC), kCurve});
    if (c.faceAcross >= 0)
      nl_.push_back({NonlinearTerm::CurveContinuity, static_cast<int>(i), {c.face, c.faceAcross},
                     std::sqrt(mc_.w_c * 0.5 * (geo_.area[c.face] + geo_.area[c.faceAcross]) / areaC), kCurve});
  }
  // --- gauge ---
  for (int t = 0; t < nF_; ++t) {
    const double w = std::sqrt(kGaugeWeight * geo_.area[t] / areaM);
    for (int k = 0; k < 3; ++k) lin_.addRow({{3 * t + k, w * kFrob[k]}}, 0, kGauge);
  }

  A_.resize(lin_.rows, 3 * nF_);
  A_.setFromTriplets(lin_.A.begin(), lin_.A.end());
  b_ = Eigen::Map<const VecX>(lin_.b.data(), lin_.rows);
  Hlin_ = SpMat(A_.transpose() * A_);
  double sum = 0;
  for (int i = 0; i < Hlin_.rows(); ++i) sum += Hlin_.coeff(i, i);
  meanDiag_ = sum / std::max<Eigen::Index>(1, Hlin_.rows());
  return Status::success();
}

Evaluated Problem::evaluate(const NonlinearTerm& term, const VecX& x) const {
  Evaluated ev;
  Vec3d g0, g1, g2;
  switch (term.kind) {
    case NonlinearTerm::Length: {
      // P(d, d, c) = ln|2d|² − ln(2|d|² + 2c) = ln 2 + ln Q − ln(Q + c), c = 1/l²   (Eq. 7 with Eq. 3)
      const LengthConstraint& L = mc_.lengths[term.index];
      const sym2::QuadFormGrad q = sym2::quadFormExp(faceLog(x, L.face), L.d, L.d);
      const double c = 1 / (L.l * L.l);
      ev.r = std::log(2.0) + std::log(q.value) - std::log(q.value + c);
      const Vec3d g = (1 / q.value - 1 / (q.value + c)) * q.grad;
      for (int k = 0; k < 3; ++k) ev.grad[k] = g[k];
      break;
    }
    case NonlinearTerm::Angle: {
      // P = ln|d1+d2|² − ln(|d1|² + |d2|² + 2γ|d1||d2|)   (Eq. 7 with Eq. 1 / Eq. 10's angle)
      const AngleConstraint& a = mc_.angles[term.index];
      const Mat2 L = faceLog(x, a.face);
      const sym2::QuadFormGrad qs = sym2::quadFormExp(L, a.d1 + a.d2, a.d1 + a.d2);
      const sym2::QuadFormGrad q1 = sym2::quadFormExp(L, a.d1, a.d1), q2 = sym2::quadFormExp(L, a.d2, a.d2);
      const double gam = a.cosAngle;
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
      const double ft = lnQ(x, c.face, c.d, &g0), fn = lnQ(x, c.faceN, dn, &g1);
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
      const double ft = lnQ(x, c.face, c.d, &g0), fx = lnQ(x, c.faceAcross, dx, &g1);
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

double Problem::energy(const VecX& x, double parts[kGroups]) const {
  const VecX r = A_ * x - b_;
  double p[kGroups] = {0, 0, 0, 0, 0};
  for (int i = 0; i < lin_.rows; ++i) p[lin_.group[i]] += r[i] * r[i];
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

void Problem::normalEquations(const VecX& x, SpMat& H, VecX& Jtr) const {
  Jtr = A_.transpose() * (A_ * x - b_);
  std::vector<Triplet> trip;
  trip.reserve(nl_.size() * 36);
  for (const auto& t : nl_) {
    const Evaluated ev = evaluate(t, x);
    const int nv = t.faces[1] >= 0 ? 6 : 3;
    auto col = [&](int k) { return 3 * t.faces[k / 3] + k % 3; };
    for (int k = 0; k < nv; ++k) {
      Jtr[col(k)] += ev.grad[k] * ev.r;
      for (int l = 0; l < nv; ++l) trip.emplace_back(col(k), col(l), ev.grad[k] * ev.grad[l]);
    }
  }
  SpMat Hnl(3 * nF_, 3 * nF_);
  Hnl.setFromTriplets(trip.begin(), trip.end());  // same positions every call: fixed pattern
  H = Hlin_ + Hnl;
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
  auto gOf = [&](int t) { return expSym(faceLog(x, t)); };
  auto lenG = [](const Mat2& g, const Vec2& d) { return 1 / std::sqrt(d.dot(g * d)); };
  auto angG = [](const Mat2& g, const Vec2& d1, const Vec2& d2) {
    const double c = d1.dot(g * d2) / std::sqrt(d1.dot(g * d1) * d2.dot(g * d2));
    return std::acos(std::clamp(c, -1.0, 1.0));
  };
  std::vector<double> size, angle, align, align0;
  for (const auto& l : mc.lengths) size.push_back(std::abs(lenG(gOf(l.face), l.d) - l.l) / l.l * 100);
  for (const auto& s : mc.scales) {
    const Mat2 g = gOf(s.face);
    const double tr = g.trace(), det = g(0, 0) * g(1, 1) - g(0, 1) * g(1, 0);
    const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    for (double lam : {tr / 2 + disc, tr / 2 - disc}) size.push_back(std::abs(1 / std::sqrt(lam) - s.s) / s.s * 100);
  }
  for (const auto& d : mc.doubles) {
    const Mat2 g = gOf(d.face);
    const double l1 = d.F.col(0).norm(), l2 = d.F.col(1).norm();
    const Vec2 d1 = d.F.col(0) / l1, d2 = d.F.col(1) / l2;
    size.push_back(std::abs(lenG(g, d1) - l1) / l1 * 100);
    size.push_back(std::abs(lenG(g, d2) - l2) / l2 * 100);
    angle.push_back(std::abs(angG(g, d1, d2) - std::acos(d.cosAngle)) * 180 / kPi);
    Mat2 C;
    C << 1, d.cosAngle, d.cosAngle, 1;
    align.push_back((d.F.transpose() * g * d.F - C).squaredNorm());
    align0.push_back((d.F.transpose() * d.F - C).squaredNorm());
  }
  for (const auto& a : mc.angles) angle.push_back(std::abs(angG(gOf(a.face), a.d1, a.d2) - std::acos(a.cosAngle)) * 180 / kPi);
  out.size_deviation_pct = meanOr(size);
  out.angle_deviation_deg = meanOr(angle);
  out.alignment_error_p50 = percentile(align, 0.5);
  out.alignment_error_p90 = percentile(align, 0.9);
  out.alignment_error_initial_p50 = percentile(align0, 0.5);
  out.alignment_error_initial_p90 = percentile(align0, 0.9);
}

std::string sci(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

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
    if (options.max_iterations < 1 || !(options.energy_tol >= 0) || !(options.gradient_tol >= 0) ||
        !(options.initial_damping >= 0) || options.max_line_search < 0) {
      res.status = Status::invalid("metric: options out of range");
      return res;
    }
    Problem pb(mesh, geometry, constraints);
    if (Status s = pb.build(); !s.ok()) {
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
      res.time_s = timer.seconds();
    };

    double E = pb.energy(x);
    if (!std::isfinite(E)) {
      res.status = Status::invalid("metric: energy is not finite at the start (constraints out of range)");
      return res;
    }
    res.energy_initial = E;
    res.energy_history.push_back(E);
    if (reportProgress(progress, "metric", 0, "iteration 0, energy " + sci(E))) {
      finish(x);
      res.status = Status::cancelled();
      return res;
    }

    SpMat H, I(3 * nF, 3 * nF);
    I.setIdentity();
    VecX Jtr;
    Eigen::SimplicialLDLT<SpMat> ldlt;
    bool analyzed = false;
    auto factor = [&](const SpMat& M) {
      if (!analyzed) {
        ldlt.analyzePattern(M);
        analyzed = true;
      }
      ldlt.factorize(M);
      return ldlt.info() == Eigen::Success;
    };

    res.linear = !pb.hasNonlinear();
    if (res.linear) {
      // Linear least squares: one factorization, x = x0 − H⁻¹ Jᵀr.
      pb.normalEquations(x, H, Jtr);
      if (!factor(H)) {
        res.status = Status::internal("metric: normal equations not positive definite");
        return res;
      }
      const VecX dx = ldlt.solve(-Jtr);
      if (!dx.allFinite()) {
        res.status = Status::internal("metric: linear solve produced non-finite values");
        return res;
      }
      const VecX xn = x + dx;
      const double En = pb.energy(xn);
      if (En <= E) {
        x = xn;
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

    double mu = options.initial_damping;
    double g0 = -1, relDec = std::numeric_limits<double>::infinity();
    std::string why = "iteration limit reached";
    for (int it = 1; it <= options.max_iterations; ++it) {
      pb.normalEquations(x, H, Jtr);
      const double gradNorm = 2 * Jtr.norm();  // ∇E = 2 Jᵀr
      if (!std::isfinite(gradNorm)) {
        why = "non-finite gradient";
        break;
      }
      if (g0 < 0) g0 = gradNorm;
      if (E <= kEnergyFloor * std::max(1.0, res.energy_initial) || gradNorm == 0 ||
          (relDec < options.energy_tol && gradNorm <= options.gradient_tol * g0)) {
        res.converged = true;
        break;
      }
      bool accepted = false;
      double En = E, pred = 0;
      VecX xn;
      for (int tries = 0; tries < 12 && !accepted; ++tries) {
        if (!factor(SpMat(H + (mu * pb.meanDiag_) * I))) {
          mu = std::max(10 * mu, 1e-12);
          continue;
        }
        const VecX dx = ldlt.solve(-Jtr);
        if (!dx.allFinite()) {
          mu = std::max(10 * mu, 1e-12);
          continue;
        }
        pred = -Jtr.dot(dx);  // first-order predicted decrease / 2
        double alpha = 1;
        for (int ls = 0; ls <= options.max_line_search; ++ls, alpha *= 0.5) {
          xn = x + alpha * dx;
          En = pb.energy(xn);
          if (std::isfinite(En) && En <= E) {
            accepted = true;
            break;
          }
        }
        if (!accepted) mu = std::max(10 * mu, 1e-12);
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
      mu = mu / 3;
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
