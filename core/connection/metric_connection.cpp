// metricConnection: see metric_connection.h for the construction and its conventions.
#include "core/connection/metric_connection.h"

#include <cmath>
#include <exception>
#include <string>

#include "core/common/timer.h"

namespace mf {
namespace {

// Largest |entry| of logG accepted: exp(±300) is still far from overflow in g = exp(𝔤) and in det g,
// while no sensible sizing field needs a scale ratio beyond e^300.
constexpr double kMaxLogEntry = 300;
// Relative asymmetry of logG tolerated (rounding in whoever wrote it); larger is refused.
constexpr double kSymmetryTol = 1e-9;

// Transport of a symmetric tensor under a rotation, on its deviatoric part only: with
// T = m I + [[p, q], [q, −p]], Rot(θ) T Rot(θ)ᵀ has (p, q) turned by 2θ and the same m. So an isotropic
// tensor is transported exactly (no rounding), which makes g ≡ I give angle == thetaBar exactly.
Mat2 rotateTensor(const Mat2& T, double theta) {
  const double m = 0.5 * (T(0, 0) + T(1, 1)), p = 0.5 * (T(0, 0) - T(1, 1)), q = 0.5 * (T(0, 1) + T(1, 0));
  Mat2 r;
  if (p == 0 && q == 0) {
    r << m, 0, 0, m;
    return r;
  }
  const double c2 = std::cos(2 * theta), s2 = std::sin(2 * theta);
  const double pr = c2 * p - s2 * q, qr = s2 * p + c2 * q;
  r << m + pr, qr, qr, m - pr;
  return r;
}

double cross2(const Vec2& x, const Vec2& y) { return x.x() * y.y() - x.y() * y.x(); }

// Largest |eigenvalue| of G⁻¹(X − G) (real: similar to the symmetric G^{-1/2}(X − G)G^{-1/2}), i.e. how
// far X is from G relative to G itself.
double relativeDeviation(const Mat2& X, const Mat2& G) {
  const Mat2 M = G.inverse() * (X - G);
  const double h = 0.5 * M.trace(), disc = std::sqrt(std::max(0.0, h * h - M.determinant()));
  return std::abs(h) + disc;
}

// An extrapolated boundary midpoint value is used only within this relative distance of G_t: a smooth
// G differs by O(h|∇G|/|G|) ≪ 1/2 there, while a larger value (rough metric) could come close to
// singular and blow up the 1-form's 1/det G.
constexpr double kMaxExtrapolationDeviation = 0.5;

// Rotation angle of the polar decomposition of M (det M > 0), see the header, step 4.
double polarAngle(const Mat2& M) { return std::atan2(M(1, 0) - M(0, 1), M(0, 0) + M(1, 1)); }

}  // namespace

ConnectionResult metricConnection(const Mesh& mesh, const Geometry& geometry, const Metric& metric,
                                  const ConnectionOptions& options) {
  Timer timer;
  ConnectionResult result;
  try {
    const std::size_t nF = mesh.n_faces(), nE = mesh.n_edges(), nH = mesh.n_halfedges();
    if (nF == 0) {
      result.status = Status::invalid("metricConnection: the mesh has no faces");
      return result;
    }
    if (geometry.area.size() != nF || geometry.cornerUV.size() != nF || geometry.thetaBar.size() != nE ||
        geometry.boundary.size() != nE) {
      result.status = Status::invalid("metricConnection: the geometry does not belong to this mesh (" +
                                      std::to_string(geometry.area.size()) + " faces, " +
                                      std::to_string(geometry.thetaBar.size()) + " edges vs mesh " +
                                      std::to_string(nF) + " faces, " + std::to_string(nE) + " edges)");
      return result;
    }
    if (metric.logG.size() != nF) {
      result.status = Status::invalid("metricConnection: the metric has " + std::to_string(metric.logG.size()) +
                                      " faces, the mesh " + std::to_string(nF));
      return result;
    }
    const int nq = options.quadrature_points;
    if (nq < 0 || nq > 200) {
      result.status = Status::invalid("metricConnection: quadrature_points must be in [0, 200], got " +
                                      std::to_string(nq));
      return result;
    }
    const GaussLegendreRule rule = gaussLegendre01(nq);
    const double kappa = options.max_gradient_ratio;
    if (!(kappa >= 0) || !std::isfinite(kappa)) {
      result.status = Status::invalid("metricConnection: max_gradient_ratio must be finite and >= 0");
      return result;
    }

    // ---------------------------------------------------------------- per face: g_t, G_t
    FaceData<Mat2> g(nF), G(nF);
    for (std::size_t t = 0; t < nF; ++t) {
      const Mat2& L = metric.logG[t];
      const double scale = L.cwiseAbs().maxCoeff();
      if (!std::isfinite(scale) || scale > kMaxLogEntry) {
        result.status = Status::invalid("metricConnection: logG of face " + std::to_string(t) +
                                        (std::isfinite(scale) ? " has an entry beyond ±300" : " is not finite"));
        return result;
      }
      if (std::abs(L(0, 1) - L(1, 0)) > kSymmetryTol * (1 + scale)) {
        result.status = Status::invalid("metricConnection: logG of face " + std::to_string(t) + " is not symmetric");
        return result;
      }
      g[t] = expSym(L);
      G[t] = sqrtExpSym(L);
      if (!G[t].allFinite() || !(G[t].determinant() > 0)) {
        result.status = Status::internal("metricConnection: sqrt(exp(logG)) of face " + std::to_string(t) +
                                         " is not SPD");
        return result;
      }
    }

    // ---------------------------------------------------------------- per edge: G_e in B̄_f0 coordinates
    EdgeData<Mat2> Ge(nE, Mat2::Identity());
    for (auto e : mesh.edges()) {
      const int i = e.idx();
      if (geometry.boundary[i]) continue;
      const int f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)).idx();
      const int f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
      // R̄ᵀ g_f1 R̄: rotation by −θ̄.
      const Mat2 gmid = 0.5 * (g[f0] + rotateTensor(g[f1], -geometry.thetaBar[i]));
      Ge[i] = sqrtSym(gmid);
      if (!Ge[i].allFinite()) {
        result.status = Status::internal("metricConnection: edge " + std::to_string(i) + " midpoint metric is not SPD");
        return result;
      }
    }

    // ---------------------------------------------------------------- per face: H_h for its 3 halfedges
    HalfedgeData<double> H(nH, 0);
    auto& cases = result.segmentCases;
    for (auto f : mesh.faces()) {
      const int t = f.idx();
      const auto& P = geometry.cornerUV[t];
      OpenMesh::SmartHalfedgeHandle hk[3];
      hk[0] = mesh.halfedge_handle(f);
      hk[1] = mesh.next_halfedge_handle(hk[0]);
      hk[2] = mesh.next_halfedge_handle(hk[1]);
      Mat2 Gk[3];  // G at the midpoint of halfedge k (corner k → corner k+1), B̄_t coordinates
      for (int k = 0; k < 3; ++k) {
        const auto e = mesh.edge_handle(hk[k]);
        const int i = e.idx();
        if (geometry.boundary[i]) Gk[k] = G[t];
        else if (hk[k] == mesh.halfedge_handle(e, 0)) Gk[k] = Ge[i];
        else Gk[k] = rotateTensor(Ge[i], geometry.thetaBar[i]);  // R̄ G_e R̄ᵀ in B̄_f1
      }
      // One boundary edge: extrapolate its midpoint value so that the interpolant's centroid value
      // is the face's own G_t (header, "Boundary edges"); kept at G_t if that is not SPD.
      if (options.boundary_extrapolation) {
        int nb = 0, kb = -1;
        for (int k = 0; k < 3; ++k)
          if (geometry.boundary[mesh.edge_handle(hk[k]).idx()]) ++nb, kb = k;
        if (nb == 1) {
          const Mat2 X = 3 * G[t] - Gk[(kb + 1) % 3] - Gk[(kb + 2) % 3];
          if (X.allFinite() && relativeDeviation(X, G[t]) <= kMaxExtrapolationDeviation) Gk[kb] = X;
        }
      }
      const Mat2 Gc = (Gk[0] + Gk[1] + Gk[2]) / 3.0;
      const Vec2 c = (P[0] + P[1] + P[2]) / 3.0;
      // Crouzeix–Raviart: G = Σ_k G_k ψ_k, ψ_k = 1 − 2 λ_{k+2}; ∇λ_i = rot90(P_{i+2} − P_{i+1}) / (2A).
      const double twoA = cross2(P[1] - P[0], P[2] - P[0]);
      if (!(twoA > 0)) {
        result.status = Status::invalid("metricConnection: face " + std::to_string(t) +
                                        " has a non-positive area in its own frame");
        return result;
      }
      Mat2 Gu = Mat2::Zero(), Gv = Mat2::Zero();
      for (int k = 0; k < 3; ++k) {
        const int i = (k + 2) % 3;
        const Vec2 edge = P[(i + 2) % 3] - P[(i + 1) % 3];
        const Vec2 gradLambda(-edge.y() / twoA, edge.x() / twoA);
        // Σ_k ∇ψ_k = 0, so subtracting Ĝ changes nothing but makes a constant field give exactly 0.
        Gu += -2 * gradLambda.x() * (Gk[k] - Gc);
        Gv += -2 * gradLambda.y() * (Gk[k] - Gc);
      }
      // Sliver guard (header, "Slivers"): the least-squares gradient of G from the neighbours'
      // values at their (unfolded) centroids, ∇_LS, measures what the data supports; a CR gradient
      // beyond κ ‖∇_LS‖ is noise amplified by a small height, and the face's midpoint values are
      // replaced by the linear field Ĝ + ∇_LS·(m_k − c) (shrunk towards Ĝ until SPD). Then, in every
      // case (also with fewer than two usable neighbours), a gradient beyond κ Q_t (Q_t the largest
      // difference quotient towards a neighbour) has its deviations G_k − Ĝ scaled to κ Q_t.
      if (kappa > 0) {
        Mat2 Mxx = Mat2::Zero();  // Σ Δc Δcᵀ
        Mat2 Ru = Mat2::Zero(), Rv = Mat2::Zero();  // Σ Δc_x ΔG, Σ Δc_y ΔG
        double Q = 0;
        int used = 0;
        for (int k = 0; k < 3; ++k) {
          const auto e = mesh.edge_handle(hk[k]);
          const int i = e.idx();
          if (geometry.boundary[i]) continue;
          const bool first = hk[k] == mesh.halfedge_handle(e, 0);
          const int nbr = mesh.face_handle(mesh.opposite_halfedge_handle(hk[k])).idx();
          const Mat2 dG = rotateTensor(G[nbr], first ? -geometry.thetaBar[i] : geometry.thetaBar[i]) - G[t];
          // Centroid offset along the dual path: its direction in t's plane, its length the path's.
          const auto pa = mesh.point(mesh.from_vertex_handle(hk[k])), pb = mesh.point(mesh.to_vertex_handle(hk[k]));
          const Vec3 m(0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1]), 0.5 * (pa[2] + pb[2]));
          const Vec3 c3 = geometry.centroid[nbr] - geometry.centroid[t];
          const Vec2 dir(c3.dot(geometry.e1[t]), c3.dot(geometry.e2[t]));
          const double dist = (m - geometry.centroid[t]).norm() + (geometry.centroid[nbr] - m).norm();
          if (!(dist > 0) || !(dir.norm() > 0)) continue;
          const Vec2 dc = dist * dir.normalized();
          Q = std::max(Q, dG.norm() / dist);
          Mxx += dc * dc.transpose();
          Ru += dc.x() * dG;
          Rv += dc.y() * dG;
          ++used;
        }
        const double gradNorm = std::sqrt(Gu.squaredNorm() + Gv.squaredNorm());
        const double detM = Mxx.determinant();
        bool replaced = false;
        if (used >= 2 && detM > 1e-12 * Mxx.trace() * Mxx.trace()) {
          const Mat2 Mi = Mxx.inverse();
          const Mat2 Lu = Mi(0, 0) * Ru + Mi(0, 1) * Rv, Lv = Mi(1, 0) * Ru + Mi(1, 1) * Rv;  // ∇_LS
          const double lsNorm = std::sqrt(Lu.squaredNorm() + Lv.squaredNorm());
          if (gradNorm > kappa * lsNorm) {
            Mat2 D[3];
            for (int k = 0; k < 3; ++k) {
              const Vec2 off = 0.5 * (P[k] + P[(k + 1) % 3]) - (P[0] + P[1] + P[2]) / 3.0;
              D[k] = off.x() * Lu + off.y() * Lv;
            }
            double s = 1;
            auto spd = [](const Mat2& X) { return X.allFinite() && X(0, 0) > 0 && X.determinant() > 0; };
            while (s > 0 && !(spd(Gc + s * D[0]) && spd(Gc + s * D[1]) && spd(Gc + s * D[2]))) s = s > 1e-3 ? 0.5 * s : 0;
            for (int k = 0; k < 3; ++k) Gk[k] = Gc + s * D[k];
            Gu = s * Lu;
            Gv = s * Lv;
            replaced = true;
          }
        }
        // In every case the gradient stays within κ Q_t.
        const double finalNorm = std::sqrt(Gu.squaredNorm() + Gv.squaredNorm());
        if (finalNorm > kappa * Q) {
          const double s = finalNorm > 0 ? kappa * Q / finalNorm : 0.0;
          for (int k = 0; k < 3; ++k) Gk[k] = Gc + s * (Gk[k] - Gc);
          Gu *= s;
          Gv *= s;
          replaced = true;
        }
        result.guardedFaces += replaced;
      }
      // Eq. 11 row vector (G₁₁,v − G₂₁,u, G₁₂,v − G₂₂,u) (0-based indices).
      const Vec2 w(Gv(0, 0) - Gu(1, 0), Gv(0, 1) - Gu(1, 1));
      const double alpha = polarAngle(Gc * G[t].inverse());
      for (int k = 0; k < 3; ++k) {
        const Vec2 d = 0.5 * (P[k] + P[(k + 1) % 3]) - c;
        const Mat2& A = Gc;
        const Mat2 D = Gk[k] - Gc;
        double integral;
        if (nq == 0) {
          const double n = w.dot(A * d), m = w.dot(D * d);
          const double a = D.determinant();
          const double b = A(0, 0) * D(1, 1) + A(1, 1) * D(0, 0) - A(0, 1) * D(1, 0) - A(1, 0) * D(0, 1);
          const double cc = A.determinant();
          const RationalIntegral ri = integrateRational(m, n, a, b, cc);
          integral = ri.value;
          ++cases[static_cast<int>(ri.kind)];
        } else {
          integral = 0;
          for (int j = 0; j < nq; ++j) {
            const Mat2 Gs = A + rule.nodes[j] * D;
            integral += rule.weights[j] * w.dot(Gs * d) / Gs.determinant();
          }
        }
        if (!std::isfinite(integral)) {
          result.status = Status::internal("metricConnection: the rotation 1-form integral in face " +
                                           std::to_string(t) + " is not finite");
          return result;
        }
        H[hk[k].idx()] = alpha + integral;
      }
    }

    // ---------------------------------------------------------------- assemble
    Connection& conn = result.connection;
    conn.toBasis = G;
    conn.angle = geometry.thetaBar;
    for (auto e : mesh.edges()) {
      const int i = e.idx();
      if (geometry.boundary[i]) continue;
      const double corr = H[mesh.halfedge_handle(e, 0).idx()] - H[mesh.halfedge_handle(e, 1).idx()];
      conn.angle[i] = geometry.thetaBar[i] + corr;
      result.maxCorrection = std::max(result.maxCorrection, std::abs(corr));
    }
  } catch (const std::exception& ex) {
    result = ConnectionResult{};
    result.status = Status::internal(std::string("metricConnection: ") + ex.what());
  } catch (...) {
    result = ConnectionResult{};
    result.status = Status::internal("metricConnection: unknown exception");
  }
  result.seconds = timer.seconds();
  return result;
}

}  // namespace mf
