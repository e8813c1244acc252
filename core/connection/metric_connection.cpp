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
      const Vec2 c = (P[0] + P[1] + P[2]) / 3.0;
      const Mat2 Gc = (Gk[0] + Gk[1] + Gk[2]) / 3.0;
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
