#include "core/field/solve_field.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <complex>
#include <exception>
#include <string>

#include "core/common/timer.h"
#include "core/field/field_indices.h"
#include "core/linalg/supernodal_cholesky.h"

namespace mf {

namespace {

using Complex = std::complex<double>;
using SparseMatrix = Eigen::SparseMatrix<Complex>;

// Edge weights w_e = ℓ/ℓ* are clamped to this range: a sliver triangle has ℓ* → 0 on its long edge,
// and an unbounded weight would make the smoothness term ill-conditioned without changing the field.
constexpr double kMinEdgeWeight = 1e-6;
constexpr double kMaxEdgeWeight = 1e6;
// Relative shift ε of the inverse power iteration: far below the smallest non-zero eigenvalue of the
// connection Laplacian of any mesh we handle (≈ 1/F relative to trace(A)/trace(M), F ≤ 2e7), so the
// iteration converges to the smallest eigenvector; large enough that A + εM factorises when A is
// singular.
constexpr double kEigenShift = 1e-10;
// Lanczos vectors kept before a restart (each is one complex vector of the faces).
constexpr int kLanczosBasis = 20;

bool finite(const Mat2& m) { return m.allFinite(); }

// w_e = ℓ_e / ℓ*_e, clamped (see kMinEdgeWeight).
double edgeWeight(const Geometry& geometry, int e) {
  const double ratio = geometry.length[e] / geometry.dualLength[e];
  return std::isfinite(ratio) ? std::clamp(ratio, kMinEdgeWeight, kMaxEdgeWeight) : kMaxEdgeWeight;
}

}  // namespace

FieldSystemResult assembleFieldSystem(const Mesh& mesh, const Geometry& geometry, const Connection& connection, int N,
                                      const std::vector<double>& diagonal) {
  FieldSystemResult r;
  try {
    const int F = static_cast<int>(mesh.n_faces());
    const int E = static_cast<int>(mesh.n_edges());
    if (static_cast<int>(diagonal.size()) != F || static_cast<int>(geometry.length.size()) != E ||
        static_cast<int>(geometry.dualLength.size()) != E || static_cast<int>(connection.angle.size()) != E) {
      r.status = Status::internal("field: the system's diagonal, geometry or connection does not match the mesh");
      return r;
    }
    // The edge residual z_f1 − ρ z_f0 with ρ = e^{i N angle_e} contributes w [1, −ρ̄; −ρ, 1] to the
    // (f0, f1) block: column f0 gets −w ρ in row f1, column f1 gets −w ρ̄ in row f0.
    r.weight.assign(E, 0.0);
    std::vector<Complex> rho(E);
    for (int e = 0; e < E; ++e) {
      if (mesh.is_boundary(mesh.edge_handle(e))) continue;
      r.weight[e] = edgeWeight(geometry, e);
      rho[e] = std::polar(1.0, N * connection.angle[e]);
      r.traceA += 2 * r.weight[e];
    }
    SparseMatrix& P = r.matrix;
    P.resize(F, F);
    P.reserve(Eigen::VectorXi::Constant(F, 4));  // valence-3 faces; a polygon face gets more by reallocation
    std::vector<std::pair<int, Complex>> column;
    for (int t = 0; t < F; ++t) {
      const auto fh = mesh.face_handle(t);
      column.clear();
      double diag = diagonal[t];
      for (auto h : mesh.fh_range(fh)) {
        const auto eh = mesh.edge_handle(h);
        if (mesh.is_boundary(eh)) continue;
        const int e = eh.idx(), o = mesh.opposite_face_handle(h).idx();
        const bool isF0 = mesh.face_handle(mesh.halfedge_handle(eh, 0)).idx() == t;
        diag += r.weight[e];
        const Complex v = isF0 ? -r.weight[e] * rho[e] : -r.weight[e] * std::conj(rho[e]);
        column.emplace_back(o, v);
      }
      column.emplace_back(t, Complex(diag, 0));
      std::stable_sort(column.begin(), column.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      for (std::size_t k = 0; k < column.size(); ++k) {
        if (k > 0 && column[k].first == column[k - 1].first) {  // two faces sharing two edges
          P.coeffRef(column[k].first, t) += column[k].second;
          continue;
        }
        P.insert(column[k].first, t) = column[k].second;
      }
    }
    P.makeCompressed();
  } catch (const std::bad_alloc&) {
    r.status = Status::invalid("field: out of memory assembling the smoothness system");
  } catch (const std::exception& e) {
    r.status = Status::internal(std::string("field: ") + e.what());
  }
  return r;
}

FieldResult solveField(const Mesh& mesh, const Geometry& geometry, const Connection& connection,
                       const std::vector<DirectionConstraint>& constraints, const FieldOptions& options,
                       const ProgressCallback& progress) {
  Timer timer;
  FieldResult r;
  const int N = options.symmetry;
  r.field.symmetry = N;
  try {
    const int F = static_cast<int>(mesh.n_faces());
    const int E = static_cast<int>(mesh.n_edges());
    // ---------------------------------------------------------------- validation
    if (N < 1 || N > kMaxSymmetry) {
      r.status = Status::invalid("symmetry: " + std::to_string(N) + " is not in [1, " +
                                 std::to_string(kMaxSymmetry) + "]");
      return r;
    }
    if (!(std::isfinite(options.alignment_weight) && options.alignment_weight >= 0)) {
      r.status = Status::invalid("alignment weight w_a must be finite and >= 0");
      return r;
    }
    if (F == 0) {
      r.status = Status::invalid("field: the mesh has no faces");
      return r;
    }
    if (static_cast<int>(geometry.area.size()) != F || static_cast<int>(geometry.e1.size()) != F ||
        static_cast<int>(geometry.length.size()) != E || static_cast<int>(geometry.dualLength.size()) != E) {
      r.status = Status::internal("field: geometry does not match the mesh");
      return r;
    }
    if (static_cast<int>(connection.toBasis.size()) != F || static_cast<int>(connection.angle.size()) != E) {
      r.status = Status::internal("field: connection does not match the mesh");
      return r;
    }
    for (int t = 0; t < F; ++t) {
      const Mat2& G = connection.toBasis[t];
      if (!finite(G) || !(G.determinant() > 0)) {
        r.status = Status::internal("field: connection basis of face " + std::to_string(t) +
                                    " is not finite or not orientation preserving");
        return r;
      }
    }
    for (int e = 0; e < E; ++e)
      if (!std::isfinite(connection.angle[e])) {
        r.status = Status::internal("field: connection angle of edge " + std::to_string(e) + " is not finite");
        return r;
      }
    if (reportProgress(progress, "field", 0, "assembling")) {
      r.status = Status::cancelled();
      return r;
    }

    // ---------------------------------------------------------------- constraints
    // Per face: W_t = Σ w (the weight of |z_t|²) and b_t = Σ w c (linear term), so that several
    // constraints on one face act as their least-squares combination.
    std::vector<double> W(F, 0.0);
    std::vector<Complex> b(F, Complex(0, 0));
    struct Used { int face; Complex c; };
    std::vector<Used> used;
    auto addConstraint = [&](int t, const Vec2& dBar, double weight) {
      const Vec2 u = connection.toBasis[t] * dBar;
      const Complex c = std::polar(1.0, N * std::atan2(u.y(), u.x()));
      W[t] += options.alignment_weight * weight;
      b[t] += options.alignment_weight * weight * c;
      used.push_back({t, c});
    };
    for (std::size_t i = 0; i < constraints.size(); ++i) {
      const DirectionConstraint& k = constraints[i];
      const std::string where = "constraint " + std::to_string(i);
      if (k.face < 0 || k.face >= F) {
        r.status = Status::invalid(where + ": face " + std::to_string(k.face) + " is not a face (mesh has " +
                                   std::to_string(F) + ")");
        return r;
      }
      if (!k.direction.allFinite() || !(k.direction.norm() > 0)) {
        r.status = Status::invalid(where + " on face " + std::to_string(k.face) + ": direction is zero or not finite");
        return r;
      }
      if (!(std::isfinite(k.weight) && k.weight >= 0)) {
        r.status = Status::invalid(where + ": weight must be finite and >= 0");
        return r;
      }
      addConstraint(k.face, k.direction, k.weight);
    }
    if (options.align_boundary) {
      for (int e = 0; e < E; ++e) {
        const auto eh = mesh.edge_handle(e);
        if (!mesh.is_boundary(eh)) continue;
        auto h = mesh.halfedge_handle(eh, 0);
        if (mesh.is_boundary(h)) h = mesh.opposite_halfedge_handle(h);  // interior side: surface on the left
        const int t = mesh.face_handle(h).idx();
        addConstraint(t, halfedgeInFace(mesh, geometry, h, t), 1.0);
      }
    }
    r.constraints = static_cast<int>(used.size());

    // ---------------------------------------------------------------- components
    // Faces joined through interior edges; each component is solved on its own (block diagonal).
    std::vector<int> component(F, -1);
    int components = 0;
    {
      std::vector<int> stack;
      for (int s = 0; s < F; ++s) {
        if (component[s] >= 0) continue;
        component[s] = components;
        stack.push_back(s);
        while (!stack.empty()) {
          const int t = stack.back();
          stack.pop_back();
          for (auto h : mesh.fh_range(mesh.face_handle(t))) {
            const auto o = mesh.opposite_face_handle(h);
            if (o.is_valid() && component[o.idx()] < 0) {
              component[o.idx()] = components;
              stack.push_back(o.idx());
            }
          }
        }
        ++components;
      }
    }
    std::vector<bool> constrained(components, false);
    for (int t = 0; t < F; ++t)
      if (W[t] > 0) constrained[component[t]] = true;

    // ---------------------------------------------------------------- assembly
    // Mass matrix M = area / mean area (dimensionless, ≈ 1 per face).
    const double meanArea = std::max(geometry.totalArea / F, 1e-300);
    std::vector<double> m(F);
    double traceM = 0;
    for (int t = 0; t < F; ++t) {
      m[t] = std::max(geometry.area[t] / meanArea, 1e-12);
      traceM += m[t];
    }
    // P = A + diag: the constraint weights on constrained components, the shift εM on free ones.
    // ε needs trace(A), i.e. the edge weights: computed here as assembleFieldSystem does.
    double traceA = 0;
    for (int e = 0; e < E; ++e)
      if (!mesh.is_boundary(mesh.edge_handle(e))) traceA += 2 * edgeWeight(geometry, e);
    const double scale = traceA > 0 ? traceA / traceM : 1.0;  // typical eigenvalue size of A
    const double epsilon = kEigenShift * scale;
    std::vector<double> diagonal(F);
    for (int t = 0; t < F; ++t) diagonal[t] = constrained[component[t]] ? W[t] : epsilon * m[t];
    FieldSystemResult system = assembleFieldSystem(mesh, geometry, connection, N, diagonal);
    if (!system.status.ok()) {
      r.status = system.status;
      return r;
    }
    const SparseMatrix& P = system.matrix;
    const EdgeData<double>& w = system.weight;
    if (reportProgress(progress, "field", 0.2, "factorising")) {
      r.status = Status::cancelled();
      return r;
    }
    SupernodalCholesky<Complex> cholesky;
    if (Status s = cholesky.compute(P); !s.ok()) {
      r.status = Status::internal("field: factorisation of the smoothness system failed: " + s.message);
      return r;
    }
    if (reportProgress(progress, "field", 0.5, "solving")) {
      r.status = Status::cancelled();
      return r;
    }

    // ---------------------------------------------------------------- solve
    Eigen::VectorXcd z = Eigen::VectorXcd::Zero(F);
    bool anyConstrained = false, anyFree = false;
    for (int c = 0; c < components; ++c) (constrained[c] ? anyConstrained : anyFree) = true;
    if (anyConstrained) {
      Eigen::VectorXcd rhs(F);
      for (int t = 0; t < F; ++t) rhs[t] = b[t];
      z = cholesky.solve(rhs);  // free components have zero rhs, so they come out zero here
    }
    int freeComponents = 0;
    for (int c = 0; c < components; ++c)
      if (!constrained[c]) ++freeComponents;
    if (freeComponents == 1) {
      // Shift-invert Lanczos: the Krylov space of K = P⁻¹M (self-adjoint in ⟨a, b⟩_M = aᴴMb),
      // whose largest Ritz value θ ≈ 1/(λ₁ + ε) gives the smallest eigenpair of A z = λ M z. It
      // converges in far fewer solves than inverse power iteration when λ₂/λ₁ is close to 1
      // (large smooth meshes), with full re-orthogonalisation and an explicit restart from the
      // Ritz vector every kLanczosBasis steps to bound the memory.
      auto mDot = [&](const Eigen::VectorXcd& u, const Eigen::VectorXcd& v) {
        // Σ m_t conj(u_t) v_t in real arithmetic (std::complex's product checks for NaN/∞ per call).
        const double* a = reinterpret_cast<const double*>(u.data());
        const double* c = reinterpret_cast<const double*>(v.data());
        double re = 0, im = 0;
        for (int t = 0; t < F; ++t) {
          const double ar = a[2 * t], ai = a[2 * t + 1], cr = c[2 * t], ci = c[2 * t + 1];
          re += m[t] * (ar * cr + ai * ci);
          im += m[t] * (ar * ci - ai * cr);
        }
        return Complex(re, im);
      };
      auto restrictToFree = [&](Eigen::VectorXcd& v) {
        for (int t = 0; t < F; ++t)
          if (constrained[component[t]]) v[t] = 0;
      };
      Eigen::VectorXcd x = Eigen::VectorXcd::Zero(F);
      for (int t = 0; t < F; ++t)
        if (!constrained[component[t]])
          x[t] = Complex(1.0 + 0.5 * std::sin(1.0 + 12.9898 * t), 0.5 * std::cos(2.0 + 78.233 * t));
      x /= std::sqrt(std::real(mDot(x, x)));
      const int maxSolves = std::max(1, options.max_eigen_iterations);
      bool converged = false;
      int solves = 0;
      Eigen::VectorXcd Mq(F);
      while (!converged && solves < maxSolves) {
        std::vector<Eigen::VectorXcd> Q{x};
        std::vector<double> alpha, beta;
        Eigen::VectorXd ritz;  // coefficients of the Ritz vector in Q
        for (int j = 0; j < kLanczosBasis && solves < maxSolves; ++j) {
          for (int t = 0; t < F; ++t) Mq[t] = m[t] * Q[j][t];
          Eigen::VectorXcd w = cholesky.solve(Mq);
          ++solves;
          restrictToFree(w);
          if (!w.allFinite()) {
            r.status = Status::internal("field: the eigen solve produced non-finite values");
            return r;
          }
          alpha.push_back(std::real(mDot(Q[j], w)));
          for (int pass = 0; pass < 2; ++pass)  // Gram–Schmidt twice: orthogonal to working precision
            for (const Eigen::VectorXcd& q : Q) w -= mDot(q, w) * q;
          beta.push_back(std::sqrt(std::max(0.0, std::real(mDot(w, w)))));
          const int k = j + 1;
          Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
          for (int i = 0; i < k; ++i) {
            T(i, i) = alpha[i];
            if (i + 1 < k) T(i, i + 1) = T(i + 1, i) = beta[i];
          }
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(T);
          const double theta = eig.eigenvalues()[k - 1];
          ritz = eig.eigenvectors().col(k - 1);
          const double residual = beta[j] * std::abs(ritz[k - 1]);  // ‖K y − θ y‖_M of the Ritz pair
          if (reportProgress(progress, "field", 0.5 + 0.45 * std::min(1.0, double(solves) / maxSolves),
                             "eigen solve " + std::to_string(solves) + ", residual " + std::to_string(residual / theta))) {
            r.status = Status::cancelled();
            return r;
          }
          if (residual <= options.eigen_tolerance * theta || beta[j] <= 1e-14 * theta) {
            converged = true;
            break;
          }
          Q.push_back(w / beta[j]);
        }
        Eigen::VectorXcd y = Eigen::VectorXcd::Zero(F);
        for (int i = 0; i < ritz.size(); ++i) y += ritz[i] * Q[i];
        x = y / std::sqrt(std::real(mDot(y, y)));
      }
      r.iterations = solves;
      for (int t = 0; t < F; ++t)
        if (!constrained[component[t]]) z[t] = x[t];
    } else if (anyFree) {
      // Several free components: inverse power iteration, normalised per component in M.
      Eigen::VectorXcd x = Eigen::VectorXcd::Zero(F);
      for (int t = 0; t < F; ++t) {
        if (constrained[component[t]]) continue;
        // Deterministic start vector, not orthogonal to any fixed eigenvector in practice.
        x[t] = Complex(1.0 + 0.5 * std::sin(1.0 + 12.9898 * t), 0.5 * std::cos(2.0 + 78.233 * t));
      }
      std::vector<double> lambdaOld(components, -1.0);
      auto normalise = [&](Eigen::VectorXcd& y, std::vector<double>* lambda) {
        std::vector<double> norm2(components, 0.0), energy(components, 0.0);
        Eigen::VectorXcd Ay;
        if (lambda) {
          Ay = P * y;  // A y = P y − diag y
          for (int t = 0; t < F; ++t) Ay[t] -= diagonal[t] * y[t];
        }
        for (int t = 0; t < F; ++t) {
          const int c = component[t];
          if (constrained[c]) continue;
          norm2[c] += m[t] * std::norm(y[t]);
          if (lambda) energy[c] += std::real(std::conj(y[t]) * Ay[t]);
        }
        for (int t = 0; t < F; ++t) {
          const int c = component[t];
          if (constrained[c] || !(norm2[c] > 0)) continue;
          y[t] /= std::sqrt(norm2[c]);
        }
        if (lambda)
          for (int c = 0; c < components; ++c) (*lambda)[c] = norm2[c] > 0 ? energy[c] / norm2[c] : 0;
      };
      normalise(x, nullptr);
      const int maxIt = std::max(1, options.max_eigen_iterations);
      for (int it = 0; it < maxIt; ++it) {
        Eigen::VectorXcd Mx(F);
        for (int t = 0; t < F; ++t) Mx[t] = m[t] * x[t];
        x = cholesky.solve(Mx);
        if (!x.allFinite()) {
          r.status = Status::internal("field: inverse power iteration produced non-finite values");
          return r;
        }
        std::vector<double> lambda(components, 0.0);
        normalise(x, &lambda);
        r.iterations = it + 1;
        bool converged = it >= 2;
        for (int c = 0; c < components; ++c) {
          if (constrained[c]) continue;
          if (std::abs(lambda[c] - lambdaOld[c]) > options.eigen_tolerance * (lambda[c] + epsilon)) converged = false;
          lambdaOld[c] = lambda[c];
        }
        if (reportProgress(progress, "field", 0.5 + 0.45 * (it + 1) / maxIt,
                           "inverse iteration " + std::to_string(it + 1))) {
          r.status = Status::cancelled();
          return r;
        }
        if (converged) break;
      }
      for (int t = 0; t < F; ++t)
        if (!constrained[component[t]]) z[t] = x[t];
    }
    if (!z.allFinite()) {
      r.status = Status::internal("field: the solve produced non-finite values");
      return r;
    }

    // ---------------------------------------------------------------- normalise, frames, energy
    FrameField& field = r.field;
    field.angle.assign(F, 0.0);
    field.frame.resize(F);
    std::vector<Complex> zHat(F);
    for (int t = 0; t < F; ++t) {
      const Complex zt = z[t];
      const double a = std::abs(zt);
      if (a > 0) {
        zHat[t] = zt / a;
        field.angle[t] = std::arg(zt) / N;
      } else {
        zHat[t] = Complex(1, 0);
        ++r.zeroFaces;
      }
      const Mat2 Ginv = connection.toBasis[t].inverse();
      const double alpha = field.angle[t];
      field.frame[t][0] = Ginv * Vec2(std::cos(alpha), std::sin(alpha));
      field.frame[t][1] = Ginv * Vec2(std::cos(alpha + 2 * kPi / N), std::sin(alpha + 2 * kPi / N));
    }
    double energy = 0;
    for (int e = 0; e < E; ++e) {
      const auto eh = mesh.edge_handle(e);
      if (mesh.is_boundary(eh)) continue;
      const int f0 = mesh.face_handle(mesh.halfedge_handle(eh, 0)).idx();
      const int f1 = mesh.face_handle(mesh.halfedge_handle(eh, 1)).idx();
      energy += w[e] * std::norm(zHat[f1] - std::polar(1.0, N * connection.angle[e]) * zHat[f0]);
    }
    for (int t = 0; t < F; ++t)
      if (W[t] > 0) energy += 2 * W[t] - 2 * std::real(std::conj(zHat[t]) * b[t]);
    r.energy = energy;
    for (const Used& u : used) {
      // Angle between Nα and N·arg(d), divided by N: the angle to the nearest of the N vectors.
      const double err = std::abs(std::arg(zHat[u.face] * std::conj(u.c))) / N;
      r.alignmentErrorMaxRad = std::max(r.alignmentErrorMaxRad, err);
    }

    // ---------------------------------------------------------------- singularities
    FieldIndicesResult idx = fieldIndices(mesh, geometry, connection, field.angle, N);
    if (!idx.status.ok()) {
      r.status = idx.status;
      return r;
    }
    field.index = std::move(idx.index);
    // Period jumps, in the connection (not the Euclidean transport of the frames: where the metric
    // turns the connection away from θ̄ by tens of degrees across one edge, e.g. at the border of a
    // scale region, the two disagree, and the Euclidean one adds singularity pairs the field has not).
    field.matching.assign(E, 0);
    for (int e = 0; e < E; ++e) {
      const auto eh = mesh.edge_handle(e);
      if (mesh.is_boundary(eh)) continue;
      const int f0 = mesh.face_handle(mesh.halfedge_handle(eh, 0)).idx();
      const int f1 = mesh.face_handle(mesh.halfedge_handle(eh, 1)).idx();
      const double x = N * (field.angle[f1] - field.angle[f0] - connection.angle[e]);
      const long k = std::lround((wrapAngle(x) - x) / (2 * kPi));
      field.matching[e] = static_cast<int>(((k % N) + N) % N);
    }
    field.singularities = std::move(idx.singularities);
    field.indexSum = idx.indexSum;
    reportProgress(progress, "field", 1.0, std::to_string(field.singularities.size()) + " singularities");
  } catch (const std::bad_alloc&) {
    r.status = Status::invalid("field: out of memory (mesh too large)");
  } catch (const std::exception& e) {
    r.status = Status::internal(std::string("field: ") + e.what());
  }
  r.seconds = timer.seconds();
  return r;
}

}  // namespace mf
