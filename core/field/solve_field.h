// solveField: the smoothest N-RoSy field (paper Sec. 4.3, N-vector fields Sec. 5.2) in a given
// connection, with soft alignment constraints.
//
// Representation (Sec. 4.3 with Sec. 5.2's ×N): per face t one complex number z_t = exp(i N α_t)
// in the field basis of t (Connection::toBasis), α_t the angle of the field's first vector.
// Energy, minimised over z ∈ C^F:
//   E(z) = Σ_{interior e}  w_e |z_f1 − e^{i N angle_e} z_f0|²          (smoothness in the connection)
//        + w_a Σ_{constraints (t, d, w)} w |z_t − c_t|²,  c_t = (toBasis_t d / |toBasis_t d|)^N
//   with w_e = ℓ_e / ℓ*_e (primal over dual edge length: the discrete Dirichlet energy of a
//   piecewise-constant field, dimensionless and scale invariant, so w_a needs no rescaling with the
//   mesh size; clamped to [kMinEdgeWeight, kMaxEdgeWeight] against slivers). The unit-norm term of
//   Sec. 4.3 is replaced by normalising z_t after the solve (DESIGN.md allows either).
//  * With constraints: one sparse Hermitian positive definite solve (A + w_a W) z = w_a W c
//    (complex F×F, SupernodalCholesky, core/linalg).
//  * Without constraints: the smoothest non-trivial field, the eigenvector of the smallest
//    eigenvalue of A z = λ M z (M = face areas / mean area), found by inverse power iteration with
//    the factorised A + εM (Knöppel, Crane, Pinkall, Schröder 2013, "Globally Optimal Direction
//    Fields", Sec. 6) — accelerated by shift-invert Lanczos when one component is free; ε = kEigenShift · trace(A)/trace(M) keeps the factorisation definite when A
//    is singular (flat connection with trivial holonomy, e.g. a flat disk or torus).
//  Both are done per connected component: a component without constraints gets its own smoothest
//  field, never the zero field.
// Singularities and indices: see field_indices.h.
#pragma once
#include <Eigen/SparseCore>
#include <array>
#include <complex>
#include <vector>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/field/connection.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

struct DirectionConstraint {
  int face = -1;
  Vec2 direction;       // in B̄_face coordinates (projected, unit in g-bar); converted with toBasis
  double weight = 1;    // multiplies w_a
};

struct FieldOptions {
  int symmetry = 4;                 // N >= 1 (at most kMaxSymmetry)
  double alignment_weight = 1e3;    // w_a, relative to the per-edge smoothness weights w_e = ℓ/ℓ* (≈ √3 on equilateral triangles)
  bool align_boundary = false;      // add boundary-tangent constraints (weight 1) on the faces along the boundary
  int max_eigen_iterations = 60;    // at most this many solves with the factorised system in the eigen solve (unconstrained components)
  double eigen_tolerance = 1e-7;    // stop at this relative residual ‖K y − θ y‖_M / θ (Lanczos, one free component) or relative change of the Rayleigh quotient (power iteration, several)
};

constexpr int kMaxSymmetry = 64;

struct Singularity {
  int vertex = -1;
  int index = 0;        // in units of 1/N: the field turns by 2π·index/N around the vertex
  bool boundary = false;
};

struct FrameField {
  int symmetry = 4;
  FaceData<double> angle;           // α_t: angle of the first vector in the field basis (Connection::toBasis)
  FaceData<std::array<Vec2, 2>> frame;  // F_t columns in B̄_t coordinates: toBasis⁻¹·Rot(α_t)·e1, toBasis⁻¹·Rot(α_t + 2π/N)·e1
  std::vector<Singularity> singularities;
  VertexData<int> index;            // per vertex, units of 1/N (0 at regular vertices)
  // Per interior edge (f0 = face(h(e,0)) → f1), the period jump r_e ∈ {0..N−1} in the connection the
  // field was solved in: vector k of f0, transported by the connection, is (nearest to) vector k − r_e
  // of f1, i.e. r_e = (d_e − N(α_f1 − α_f0 − angle_e)) / 2π with d_e field_indices.h's wrapped jump,
  // so Σ ±r_e around a vertex ≡ its index (mod N). 0 on boundary edges. Empty for a field built by
  // hand (then quads match frames by their Euclidean transport, cut_graph.h).
  EdgeData<int> matching;
  long indexSum = 0;                // Σ index, units of 1/N: equals N·χ (Poincaré–Hopf)
};

struct FieldResult {
  Status status;
  FrameField field;
  double energy = 0;            // E(z) of the normalised field
  double seconds = 0;
  int constraints = 0;          // alignment constraints used (given + boundary)
  int iterations = 0;           // solves with the factorised system in the eigen solve (0 when every component is constrained)
  int zeroFaces = 0;            // faces where the solve gave z_t = 0 exactly (α_t set to 0)
  double alignmentErrorMaxRad = 0;  // max over constraints of the angle between d and the nearest field vector (in g)
};

// The Hermitian F×F system matrix of the smoothness energy, A + diag(diagonal), with
// z^H A z = Σ_{interior e} w_e |z_f1 − e^{i N angle_e} z_f0|² (both triangles stored, compressed
// columns, sorted rows), as solveField factorises it; weight[e] = w_e (0 on boundary edges).
// Assembled column by column (each face's column holds the face and its ≤ 3 neighbours).
struct FieldSystemResult {
  Status status;
  Eigen::SparseMatrix<std::complex<double>> matrix;  // A + diag(diagonal)
  EdgeData<double> weight;                           // w_e, clamped to [1e-6, 1e6]
  double traceA = 0;                                 // trace of A (without the diagonal added)
};
FieldSystemResult assembleFieldSystem(const Mesh& mesh, const Geometry& geometry, const Connection& connection, int N,
                                      const std::vector<double>& diagonal);

FieldResult solveField(const Mesh& mesh, const Geometry& geometry, const Connection& connection,
                       const std::vector<DirectionConstraint>& constraints, const FieldOptions& options,
                       const ProgressCallback& progress = {});

}  // namespace mf
