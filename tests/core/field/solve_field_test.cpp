// solveField and fieldIndices: Poincaré–Hopf over the test meshes for several N, alignment within
// the bound the optimality condition gives, the flat square, unit norm, invalid input, cancel.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <set>
#include <string>

#include "core/field/connection.h"
#include "core/field/field_indices.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "field_test_meshes.h"
#include "test_meshes.h"

namespace mf {
namespace {

using test::MeshSet;

// Meshes of `set` that are also in MeshSet::Small (the property tests run several solves each).
std::vector<std::string> smallMeshes(MeshSet set) {
  auto all = test::testMeshes(set);
  auto small = test::testMeshes(MeshSet::Small);
  std::set<std::string> keep(small.begin(), small.end());
  std::vector<std::string> out;
  for (auto& p : all)
    if (keep.count(p)) out.push_back(p);
  return out;
}

struct Loaded {
  Mesh mesh;
  Geometry geometry;
};

Loaded load(const std::string& path) {
  Loaded l;
  LoadMeshResult r = loadMeshFromFile(path);
  EXPECT_TRUE(r.status.ok()) << path << ": " << r.status.message;
  l.mesh = r.mesh;
  GeometryResult g = computeGeometry(l.mesh);
  EXPECT_TRUE(g.status.ok()) << path << ": " << g.status.message;
  l.geometry = g.geometry;
  return l;
}

Loaded fromMesh(Mesh mesh) {
  Loaded l;
  l.mesh = std::move(mesh);
  GeometryResult g = computeGeometry(l.mesh);
  EXPECT_TRUE(g.status.ok()) << g.status.message;
  l.geometry = g.geometry;
  return l;
}

// A connection that is not the Euclidean one: toBasis a random SPD matrix per face and the angles
// perturbed by up to 0.2 rad per edge (as a metric's correction would), so the index formula's
// K_v correction and the boundary ρ terms are exercised. Poincaré–Hopf must still hold exactly.
Connection perturbedConnection(const Mesh& mesh, const Geometry& g, unsigned seed) {
  Connection c = euclideanConnection(g);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& G : c.toBasis) {
    const double s = std::exp(0.5 * u(rng)), r = std::exp(0.5 * u(rng)), phi = 3 * u(rng);
    const Mat2 R = rotation(phi);
    G = R * Eigen::Vector2d(s, r).asDiagonal() * R.transpose();
  }
  for (int e = 0; e < int(mesh.n_edges()); ++e)
    if (!mesh.is_boundary(mesh.edge_handle(e))) c.angle[e] += 0.2 * u(rng);
  return c;
}

// Property: Σ indices = N χ (Poincaré–Hopf), on every closed small mesh, N ∈ {1, 2, 4, 6}, for the
// smoothest field in the Euclidean connection and in a perturbed one. Indices are integers exactly
// (fieldIndices refuses otherwise), so the comparison is exact.
TEST(SolveField, PoincareHopfClosedMeshes) {
  auto paths = smallMeshes(MeshSet::Closed);
  ASSERT_FALSE(paths.empty());
  for (const auto& path : paths) {
    SCOPED_TRACE(path);
    Loaded l = load(path);
    const long chi = test::eulerCharacteristic(l.mesh);
    for (int N : {1, 2, 4, 6}) {
      SCOPED_TRACE("N=" + std::to_string(N));
      FieldOptions o;
      o.symmetry = N;
      FieldResult r = solveField(l.mesh, l.geometry, euclideanConnection(l.geometry), {}, o);
      ASSERT_TRUE(r.status.ok()) << r.status.message;
      EXPECT_EQ(r.field.indexSum, N * chi);
      long sum = 0;
      for (int i : r.field.index) sum += i;
      EXPECT_EQ(sum, N * chi);
      for (const auto& s : r.field.singularities) EXPECT_FALSE(s.boundary);
    }
    FieldOptions o;
    FieldResult r = solveField(l.mesh, l.geometry, perturbedConnection(l.mesh, l.geometry, 7), {}, o);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_EQ(r.field.indexSum, 4 * chi);
  }
}

// Property: with the field aligned to the boundary, Σ indices over interior AND boundary vertices
// = N χ on every small mesh with boundary; and the sum holds for a free (unaligned) field too, by the
// telescoping of the boundary terms (field_indices.h). examples/ has no mesh with boundary, so a
// flat square built in code always runs too.
TEST(SolveField, PoincareHopfMeshesWithBoundary) {
  auto paths = smallMeshes(MeshSet::WithBoundary);
  paths.insert(paths.begin(), "<flat square>");
  for (const auto& path : paths) {
    SCOPED_TRACE(path);
    Loaded l = path == "<flat square>" ? fromMesh(test::flatSquare(9)) : load(path);
    const long chi = test::eulerCharacteristic(l.mesh);
    for (int N : {1, 2, 4, 6}) {
      SCOPED_TRACE("N=" + std::to_string(N));
      FieldOptions o;
      o.symmetry = N;
      o.align_boundary = true;
      FieldResult r = solveField(l.mesh, l.geometry, euclideanConnection(l.geometry), {}, o);
      ASSERT_TRUE(r.status.ok()) << r.status.message;
      EXPECT_EQ(r.field.indexSum, N * chi);
      EXPECT_GT(r.constraints, 0);
    }
    FieldOptions o;  // free boundary, perturbed connection
    FieldResult r = solveField(l.mesh, l.geometry, perturbedConnection(l.mesh, l.geometry, 11), {}, o);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_EQ(r.field.indexSum, 4 * chi);
    o.align_boundary = true;
    r = solveField(l.mesh, l.geometry, perturbedConnection(l.mesh, l.geometry, 13), {}, o);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_EQ(r.field.indexSum, 4 * chi);
  }
}

// Alignment. At the minimiser, the gradient at a constrained face t vanishes:
//   W (z_t − c) = −(A z)_t = Σ_{e∋t} w_e (r_e z_j − z_t),
// and |z| ≤ 1 everywhere (each z_t is a convex combination of unit-or-smaller values: maximum
// principle), so |z_t − c| ≤ 2 Σ_{e∋t} w_e / W. The angle of z_t/|z_t| to c is at most
// asin(|z_t − c|) ≤ 1.6·|z_t − c| for |z_t − c| < 0.5, and α's error is that divided by N.
// With w_a = 1e9 the bound is ~1e-8 rad: the brief's 1e-6 with a wide margin for rounding.
TEST(SolveField, ConstrainedFacesAlignedWithinOptimalityBound) {
  for (const std::string name : {"spot.obj", "cube.obj", "bob_small.obj"}) {
    SCOPED_TRACE(name);
    Loaded l = load(test::examplesDir() + "/" + name);
    const int F = int(l.mesh.n_faces());
    std::vector<DirectionConstraint> cs;
    std::mt19937 rng(3);
    for (int k = 0; k < 3; ++k) {
      DirectionConstraint c;
      c.face = int(rng() % F);
      const double a = std::uniform_real_distribution<double>(0, 2 * kPi)(rng);
      c.direction = Vec2(std::cos(a), std::sin(a));
      cs.push_back(c);
    }
    for (double wa : {1e3, 1e6, 1e9}) {
      FieldOptions o;
      o.alignment_weight = wa;
      FieldResult r = solveField(l.mesh, l.geometry, euclideanConnection(l.geometry), cs, o);
      ASSERT_TRUE(r.status.ok()) << r.status.message;
      for (const auto& c : cs) {
        double sumW = 0;
        for (auto h : l.mesh.fh_range(l.mesh.face_handle(c.face))) {
          const int e = l.mesh.edge_handle(h).idx();
          if (!l.mesh.is_boundary(l.mesh.edge_handle(e))) sumW += l.geometry.length[e] / l.geometry.dualLength[e];
        }
        const double bound = 1.6 * 2 * sumW / wa / 4;
        const double alpha = r.field.angle[c.face];
        const double err = std::abs(wrapAngle(4 * (alpha - std::atan2(c.direction.y(), c.direction.x())))) / 4;
        if (bound < 0.1) {
          EXPECT_LE(err, bound * (1 + 1e-6) + 1e-12) << "w_a = " << wa << " face " << c.face;
        }
        if (wa >= 1e9) EXPECT_LT(err, 1e-6);
        EXPECT_LE(err, r.alignmentErrorMaxRad + 1e-15);
      }
    }
  }
}

// The flat square with the field aligned to its boundary: the constant field (the x axis, a cross
// for N = 4) has zero energy, so it is the exact minimiser; the solve reproduces it to rounding
// (1e-9 leaves room for cond(A)·ε on 800 faces). No interior vertex is singular and each of the
// four corners (boundary turning π/2) carries index N·(π/2)/(2π) = 1; Σ = 4 = N χ.
TEST(SolveField, FlatSquareBoundaryAlignedIsConstant) {
  Loaded l = fromMesh(test::flatSquare(20));
  FieldOptions o;
  o.symmetry = 4;
  o.align_boundary = true;
  FieldResult r = solveField(l.mesh, l.geometry, euclideanConnection(l.geometry), {}, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  double worst = 0;
  for (auto f : l.mesh.faces()) {
    const int t = f.idx();
    const Vec2 d = r.field.frame[t][0];
    const Vec3 world = d.x() * l.geometry.e1[t] + d.y() * l.geometry.e2[t];
    EXPECT_NEAR(world.z(), 0, 1e-12);
    // N × (world angle) ≡ 0: the frame contains the x axis.
    worst = std::max(worst, std::abs(wrapAngle(4 * std::atan2(world.y(), world.x()))));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(r.energy, 1e-12);
  int corners = 0;
  for (auto v : l.mesh.vertices()) {
    const auto p = l.mesh.point(v);
    const bool corner = (p[0] == 0 || p[0] == 1) && (p[1] == 0 || p[1] == 1);
    if (corner) {
      EXPECT_EQ(r.field.index[v.idx()], 1) << "corner " << v.idx();
      ++corners;
    } else {
      EXPECT_EQ(r.field.index[v.idx()], 0) << "vertex " << v.idx();
    }
  }
  EXPECT_EQ(corners, 4);
  EXPECT_EQ(r.field.indexSum, 4);
  EXPECT_EQ(r.field.singularities.size(), 4u);
}

// Without constraints the flat square's connection Laplacian is singular (the constant field has
// zero energy): the shifted inverse iteration must still return that non-zero constant field.
TEST(SolveField, FlatSquareUnconstrainedIsConstantNotZero) {
  Loaded l = fromMesh(test::flatSquare(12));
  FieldResult r = solveField(l.mesh, l.geometry, euclideanConnection(l.geometry), {}, FieldOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.zeroFaces, 0);
  EXPECT_LT(r.energy, 1e-9);
  int interior = 0;
  for (const auto& s : r.field.singularities) interior += !s.boundary;
  EXPECT_EQ(interior, 0);
  EXPECT_EQ(r.field.indexSum, 4);
}

// Unconstrained fields are non-zero with unit norm per face in the field basis (normalise-after-
// solve; rounding 1e-12), and their frames are g-orthonormal for g = toBasisᵀ toBasis: |F_1|_g = 1,
// ⟨F_1, F_2⟩_g = cos(2π/N). They are also smoother than the field z_t = 1 (the first vector along
// each face's e1), which is far from smooth.
TEST(SolveField, UnconstrainedFieldIsUnitAndSmooth) {
  std::vector<Loaded> meshes;
  meshes.push_back(fromMesh(test::sphere(3)));
  meshes.push_back(load(test::examplesDir() + "/bob_small.obj"));
  meshes.push_back(load(test::examplesDir() + "/spot.obj"));
  for (auto& l : meshes) {
    for (bool perturbed : {false, true}) {
      Connection c = perturbed ? perturbedConnection(l.mesh, l.geometry, 5) : euclideanConnection(l.geometry);
      for (int N : {1, 4, 6}) {
        FieldOptions o;
        o.symmetry = N;
        FieldResult r = solveField(l.mesh, l.geometry, c, {}, o);
        ASSERT_TRUE(r.status.ok()) << r.status.message;
        EXPECT_EQ(r.zeroFaces, 0);
        EXPECT_GT(r.iterations, 0);
        for (std::size_t t = 0; t < l.mesh.n_faces(); ++t) {
          const Mat2 g = c.toBasis[t].transpose() * c.toBasis[t];
          const Vec2 &f1 = r.field.frame[t][0], &f2 = r.field.frame[t][1];
          ASSERT_NEAR(f1.dot(g * f1), 1, 1e-12);
          ASSERT_NEAR(f2.dot(g * f2), 1, 1e-12);
          ASSERT_NEAR(f1.dot(g * f2), std::cos(2 * kPi / N), 1e-12);
        }
        // Energy of z_t = 1.
        double e1 = 0;
        for (auto e : l.mesh.edges()) {
          if (l.mesh.is_boundary(e)) continue;
          const double w = l.geometry.length[e.idx()] / l.geometry.dualLength[e.idx()];
          e1 += w * std::norm(1.0 - std::polar(1.0, N * c.angle[e.idx()]));
        }
        EXPECT_LT(r.energy, e1);
        EXPECT_EQ(r.field.indexSum, N * test::eulerCharacteristic(l.mesh));
      }
    }
  }
}

// The unconstrained field is the smallest generalized eigenvector of (A, M) (solve_field.h), checked
// against a dense Hermitian eigensolver on bob_small (500 faces), for a Euclidean and a perturbed
// connection. The eigen solve stops at a relative Ritz residual τ = 1e-7; the eigenvector's error is
// then ≤ τ/gap (gap = relative distance to λ₂, asserted ≥ 1e-3 so the bound is ≤ 1e-4), and a face's
// angle error ≤ that over |v_t|/‖v‖_rms, so 1e-2 rad on faces with |v_t| ≥ ½‖v‖_rms is a safe bound.
TEST(SolveField, UnconstrainedFieldIsTheSmallestEigenvector) {
  Loaded l = load(test::examplesDir() + "/bob_small.obj");
  const int F = int(l.mesh.n_faces());
  for (bool perturbed : {false, true}) {
    Connection c = perturbed ? perturbedConnection(l.mesh, l.geometry, 11) : euclideanConnection(l.geometry);
    const int N = 4;
    Eigen::MatrixXcd A = Eigen::MatrixXcd::Zero(F, F);
    for (auto e : l.mesh.edges()) {
      if (l.mesh.is_boundary(e)) continue;
      const int f0 = l.mesh.face_handle(l.mesh.halfedge_handle(e, 0)).idx();
      const int f1 = l.mesh.face_handle(l.mesh.halfedge_handle(e, 1)).idx();
      const double w = std::clamp(l.geometry.length[e.idx()] / l.geometry.dualLength[e.idx()], 1e-6, 1e6);
      const std::complex<double> rN = std::polar(1.0, N * c.angle[e.idx()]);
      A(f0, f0) += w;
      A(f1, f1) += w;
      A(f1, f0) -= w * rN;
      A(f0, f1) -= w * std::conj(rN);
    }
    Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(F, F);
    const double meanArea = l.geometry.totalArea / F;
    for (int t = 0; t < F; ++t) M(t, t) = l.geometry.area[t] / meanArea;
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXcd> eig(A, M);
    ASSERT_EQ(eig.info(), Eigen::Success);
    const double l1 = eig.eigenvalues()[0], l2 = eig.eigenvalues()[1];
    ASSERT_GT((l2 - l1) / l2, 1e-3) << "bob_small's two smallest eigenvalues are too close for this test";
    const Eigen::VectorXcd v = eig.eigenvectors().col(0);
    FieldOptions o;
    o.symmetry = N;
    FieldResult r = solveField(l.mesh, l.geometry, c, {}, o);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    std::complex<double> phase(0, 0);
    for (int t = 0; t < F; ++t) phase += std::conj(std::polar(1.0, N * r.field.angle[t])) * v[t];
    const double rms = v.norm() / std::sqrt(double(F));
    double worst = 0;
    for (int t = 0; t < F; ++t) {
      if (std::abs(v[t]) < 0.5 * rms) continue;
      const std::complex<double> ours = std::polar(1.0, N * r.field.angle[t]) * phase / std::abs(phase);
      worst = std::max(worst, std::abs(std::arg(ours / v[t])));
    }
    EXPECT_LT(worst, 1e-2) << (perturbed ? "perturbed" : "euclidean") << " connection, " << r.iterations << " solves";
    EXPECT_LT(r.iterations, o.max_eigen_iterations);  // converged before the cap
  }
}

// A mesh of two disjoint spheres: each component gets its own smoothest field (never zero), also
// when only one component carries a constraint.
TEST(SolveField, EveryComponentGetsAField) {
  Mesh m = test::sphere(2);
  const int F1 = int(m.n_faces());
  Mesh other = test::sphere(2);
  std::vector<Mesh::VertexHandle> map;
  for (auto v : other.vertices()) {
    auto p = other.point(v);
    map.push_back(m.add_vertex(Mesh::Point(p[0] + 3, p[1], p[2])));
  }
  for (auto f : other.faces()) {
    std::vector<Mesh::VertexHandle> vs;
    for (auto v : other.fv_range(f)) vs.push_back(map[v.idx()]);
    m.add_face(vs);
  }
  Loaded l = fromMesh(m);
  DirectionConstraint c;
  c.face = 0;
  c.direction = Vec2(1, 0);
  FieldResult r = solveField(l.mesh, l.geometry, euclideanConnection(l.geometry), {c}, FieldOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.zeroFaces, 0);
  EXPECT_GT(r.iterations, 0);  // the free component used the eigen solve
  EXPECT_EQ(r.field.indexSum, 4 * 4);  // χ = 2 + 2
  EXPECT_GT(int(l.mesh.n_faces()), F1);
}

TEST(SolveField, InvalidInputIsRefusedWithAMessage) {
  Loaded l = fromMesh(test::flatSquare(3));
  Connection c = euclideanConnection(l.geometry);
  FieldOptions o;
  o.symmetry = 0;
  FieldResult r = solveField(l.mesh, l.geometry, c, {}, o);
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("symmetry"), std::string::npos);

  DirectionConstraint bad;
  bad.face = 1000;
  bad.direction = Vec2(1, 0);
  r = solveField(l.mesh, l.geometry, c, {bad}, FieldOptions{});
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find("1000"), std::string::npos);

  bad.face = 0;
  bad.direction = Vec2(0, 0);
  r = solveField(l.mesh, l.geometry, c, {bad}, FieldOptions{});
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  bad.direction = Vec2(std::nan(""), 1);
  r = solveField(l.mesh, l.geometry, c, {bad}, FieldOptions{});
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);

  Connection wrong = c;
  wrong.angle.pop_back();
  r = solveField(l.mesh, l.geometry, wrong, {}, FieldOptions{});
  EXPECT_EQ(r.status.code, StatusCode::Internal);
}

TEST(SolveField, CancelStopsTheSolve) {
  Loaded l = fromMesh(test::sphere(2));
  int calls = 0;
  ProgressCallback cancel = [&](const Progress& p) {
    EXPECT_EQ(p.stage, "field");
    ++calls;
    return ProgressAction::Cancel;
  };
  FieldResult r = solveField(l.mesh, l.geometry, euclideanConnection(l.geometry), {}, FieldOptions{}, cancel);
  EXPECT_EQ(r.status.code, StatusCode::Cancelled);
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace mf

namespace mf {
namespace {

TEST(SolveField, AssembledSystemIsTheDocumentedEnergy) {
  // z^H (A + diag d) z = Σ_{interior e} w_e |z_f1 − e^{i N angle_e} z_f0|² + Σ_t d_t |z_t|² for any z,
  // and the matrix is Hermitian. Both sides sum O(F) terms of size O(max w·|z|²): rounding ≤ F·ε
  // relative, so 1e-10 relative (F ≤ 1e4 here) leaves a margin of ~10².
  for (const std::string& path : test::testMeshes(MeshSet::Small)) {
    Loaded l = load(path);
    const int F = static_cast<int>(l.mesh.n_faces());
    const Connection c = perturbedConnection(l.mesh, l.geometry, 21);
    std::mt19937 rng(22);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<double> d(F);
    Eigen::VectorXcd z(F);
    for (int t = 0; t < F; ++t) {
      d[t] = 0.5 + 0.5 * u(rng);
      z[t] = std::complex<double>(u(rng), u(rng));
    }
    for (const int N : {1, 4}) {
      const FieldSystemResult s = assembleFieldSystem(l.mesh, l.geometry, c, N, d);
      ASSERT_TRUE(s.status.ok()) << path << ": " << s.status.message;
      const Eigen::SparseMatrix<std::complex<double>> H = s.matrix.adjoint();
      EXPECT_EQ((s.matrix - H).norm(), 0.0) << path;  // entries are set as exact conjugates
      double energy = 0, scale = 0;
      for (int e = 0; e < static_cast<int>(l.mesh.n_edges()); ++e) {
        const auto eh = l.mesh.edge_handle(e);
        if (l.mesh.is_boundary(eh)) {
          EXPECT_EQ(s.weight[e], 0.0);
          continue;
        }
        const int f0 = l.mesh.face_handle(l.mesh.halfedge_handle(eh, 0)).idx();
        const int f1 = l.mesh.face_handle(l.mesh.halfedge_handle(eh, 1)).idx();
        EXPECT_GT(s.weight[e], 0.0);
        energy += s.weight[e] * std::norm(z[f1] - std::polar(1.0, N * c.angle[e]) * z[f0]);
        scale += s.weight[e] * (std::norm(z[f0]) + std::norm(z[f1]));
      }
      for (int t = 0; t < F; ++t) {
        energy += d[t] * std::norm(z[t]);
        scale += d[t] * std::norm(z[t]);
      }
      const std::complex<double> q = z.dot(s.matrix * z);  // z^H P z
      EXPECT_NEAR(q.real(), energy, 1e-10 * scale) << path << " N=" << N;
      EXPECT_NEAR(q.imag(), 0.0, 1e-10 * scale) << path << " N=" << N;
    }
    EXPECT_FALSE(assembleFieldSystem(l.mesh, l.geometry, c, 4, std::vector<double>(F + 1, 1.0)).status.ok());
  }
}

}  // namespace
}  // namespace mf

namespace mf {
namespace {

// Property: FrameField::matching is the field's period jump in its own connection, so around every
// interior vertex Σ ±r_e ≡ index (mod N) (the cut graph's sum, CCW: +r_e when the fan leaves f0
// across e). Exact integers, so compared exactly; in the Euclidean and a strongly perturbed
// connection (random SPD bases, ±0.2 rad per edge), N = 4 and 6, on every small closed mesh.
TEST(SolveField, MatchingSumsToTheIndexAroundEveryVertex) {
  auto paths = smallMeshes(MeshSet::Closed);
  ASSERT_FALSE(paths.empty());
  for (const auto& path : paths) {
    SCOPED_TRACE(path);
    Loaded l = load(path);
    for (int N : {4, 6}) {
      for (int perturbed = 0; perturbed < 2; ++perturbed) {
        SCOPED_TRACE("N=" + std::to_string(N) + (perturbed ? " perturbed" : " euclidean"));
        FieldOptions o;
        o.symmetry = N;
        const Connection c = perturbed ? perturbedConnection(l.mesh, l.geometry, 11) : euclideanConnection(l.geometry);
        FieldResult r = solveField(l.mesh, l.geometry, c, {}, o);
        ASSERT_TRUE(r.status.ok()) << r.status.message;
        ASSERT_EQ(r.field.matching.size(), l.mesh.n_edges());
        int wrong = 0;
        for (auto vh : l.mesh.vertices()) {
          if (l.mesh.is_boundary(vh)) continue;
          int sum = 0;
          for (auto oh : l.mesh.voh_range(vh)) {
            const auto crossed = l.mesh.prev_halfedge_handle(oh);
            const int e = l.mesh.edge_handle(crossed).idx();
            const int f0 = l.mesh.face_handle(l.mesh.halfedge_handle(l.mesh.edge_handle(e), 0)).idx();
            sum += l.mesh.face_handle(oh).idx() == f0 ? r.field.matching[e] : -r.field.matching[e];
          }
          if (((sum - r.field.index[vh.idx()]) % N + N) % N != 0) ++wrong;
        }
        EXPECT_EQ(wrong, 0);
      }
    }
  }
}

}  // namespace
}  // namespace mf
