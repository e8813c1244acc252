// Seamless integer-grid parameterization (paper Sec. 5.1, Eq. 9; core/quads/parameterize.h): the
// integer conditions after rounding, the transitions' consistency around every vertex, the exactness
// of the low-rank (Schur-complement) rounding updates against refactorizing after every rounding,
// and fold-free maps where an exact grid exists.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/field/connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/quads/cut_graph.h"
#include "core/quads/parameterize.h"
#include "quad_test_fields.h"
#include "test_meshes.h"

namespace mf {
namespace {

int cornerOf(const Mesh& mesh, Mesh::HalfedgeHandle h) {
  auto h0 = mesh.halfedge_handle(mesh.face_handle(h));
  if (h == h0) return 0;
  if (h == mesh.next_halfedge_handle(h0)) return 1;
  return 2;
}

struct Case {
  std::string name;
  Mesh mesh;
  Geometry geometry;
  CutGraph cut;
};

// A field aligned to the features and boundaries (as the quads tests build it), its cut graph.
bool buildCase(const std::string& path, Case& out) {
  auto loaded = loadMeshFromFile(path);
  if (!loaded.status.ok()) return false;
  auto geo = computeGeometry(loaded.mesh);
  if (!geo.status.ok()) return false;
  const auto constraints = test::featureAlignedConstraints(loaded.mesh, geo.geometry);
  FieldOptions fo;
  fo.symmetry = 4;
  auto field = solveField(loaded.mesh, geo.geometry, euclideanConnection(geo.geometry), constraints, fo);
  if (!field.status.ok()) return false;
  auto cut = computeCutGraph(loaded.mesh, geo.geometry, field.field);
  if (!cut.status.ok()) return false;
  out.name = path.substr(path.find_last_of('/') + 1);
  out.mesh = std::move(loaded.mesh);
  out.geometry = std::move(geo.geometry);
  out.cut = std::move(cut.cut);
  return true;
}

// The small meshes of the suite (examples always, shared ones when present), up to 4k faces.
std::vector<Case>& cases() {
  static std::vector<Case> all = [] {
    std::vector<Case> v;
    for (const std::string& path : test::testMeshes(test::MeshSet::Small)) {
      Case c;
      if (buildCase(path, c) && c.mesh.n_faces() <= 4000) v.push_back(std::move(c));
    }
    return v;
  }();
  return all;
}

// |uv| stays below ~1e3 here (a few hundred quads), so rounding errors of the exact identities
// below are ~1e3 · 1e-16 · (condition of the reduced system ~1e8 from the gauge spring) ≈ 1e-5 in
// the worst case; the direct solves do far better in practice. 1e-6 separates "exact" from "off by
// a fraction of a quad" (an integer condition missed by rounding is off by ≥ 1e-3 typically).
constexpr double kExact = 1e-6;

// The largest distance between the two maps' uv at any corner (grid cells), over faces of both.
double maxUvDifference(const SeamlessMap& a, const SeamlessMap& b) {
  double d = 0;
  for (std::size_t t = 0; t < a.uv.size() && t < b.uv.size(); ++t)
    for (int k = 0; k < 3; ++k) d = std::max(d, (a.uv[t][k] - b.uv[t][k]).norm());
  return d;
}

TEST(Parameterize, IntegerConditionsHoldAfterRounding) {
  ASSERT_FALSE(cases().empty());
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    ParameterizeOptions po;
    po.target_quads = 400;
    auto r = parameterize(c.mesh, c.geometry, c.cut, po);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_EQ(r.unroundable, 0);
    EXPECT_LT(r.maxIntegerResidual, kExact);
    EXPECT_EQ(r.integerVariables, r.freeIntegers);
    std::printf("[parameterize] %s: %d free unknowns, %d integers, %d factorizations, folds %d -> %zu, %.3f s\n",
                c.name.c_str(), r.freeVariables, r.freeIntegers, r.solves, r.foldsBeforeRounding,
                r.map.flippedFaces.size(), r.seconds);
    // Every singular vertex of the map (the cut's, less the cancelled pairs) sits on an integer
    // point, in every face around it.
    ASSERT_EQ(r.singularity.size(), c.mesh.n_vertices());
    for (auto vh : c.mesh.vertices()) {
      if (r.singularity[vh.idx()] == 0) continue;
      for (auto oh : c.mesh.voh_range(vh)) {
        if (c.mesh.is_boundary(oh)) continue;
        Vec2 u = r.map.uv[c.mesh.face_handle(oh).idx()][cornerOf(c.mesh, oh)];
        EXPECT_NEAR(u.x(), std::round(u.x()), kExact) << "singular vertex " << vh.idx();
        EXPECT_NEAR(u.y(), std::round(u.y()), kExact) << "singular vertex " << vh.idx();
      }
    }
    // Across every interior edge, both endpoints map by the edge's transition with an integer
    // translation (map.translation is rounded: the uv must agree with it exactly).
    for (auto eh : c.mesh.edges()) {
      if (c.mesh.is_boundary(eh)) continue;
      int e = eh.idx();
      auto h0 = c.mesh.halfedge_handle(eh, 0), h1 = c.mesh.halfedge_handle(eh, 1);
      int f0 = c.mesh.face_handle(h0).idx(), f1 = c.mesh.face_handle(h1).idx();
      const std::array<std::pair<Vec2, Vec2>, 2> ends{
          std::make_pair(r.map.uv[f0][cornerOf(c.mesh, h0)], r.map.uv[f1][cornerOf(c.mesh, c.mesh.next_halfedge_handle(h1))]),
          std::make_pair(r.map.uv[f0][cornerOf(c.mesh, c.mesh.next_halfedge_handle(h0))], r.map.uv[f1][cornerOf(c.mesh, h1)])};
      for (const auto& [u0, u1] : ends) {
        Vec2 mapped = rotateQuarter(u0, r.map.rotation[e]) + r.map.translation[e];
        EXPECT_LT((mapped - u1).norm(), kExact) << "edge " << e;
      }
      if (!r.map.cut[e]) EXPECT_EQ(r.map.translation[e], Vec2::Zero());
    }
  }
}

TEST(Parameterize, TransitionsComposeToTheSingularityAroundEveryVertex) {
  // Around an interior vertex, composing the transitions of the edges crossed counter-clockwise
  // gives Rot(s·90°) with s its singularity index (identity for a regular vertex), and the
  // composition fixes the vertex's own uv: for a regular vertex the composed translation is 0.
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    ParameterizeOptions po;
    po.target_quads = 400;
    auto r = parameterize(c.mesh, c.geometry, c.cut, po);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    for (auto vh : c.mesh.vertices()) {
      if (c.mesh.is_boundary(vh)) continue;
      int rot = 0;
      Vec2 trans = Vec2::Zero();  // composed map: u ↦ Rot(rot) u + trans, from the first face's chart
      // Walk the fan counter-clockwise: from face(h) across edge(prev(h)) to the next face.
      Mesh::HalfedgeHandle h0 = *c.mesh.voh_range(vh).begin(), h = h0;
      const Vec2 start = r.map.uv[c.mesh.face_handle(h0).idx()][cornerOf(c.mesh, h0)];
      do {
        auto crossed = c.mesh.prev_halfedge_handle(h);
        int e = c.mesh.edge_handle(crossed).idx();
        int from = c.mesh.face_handle(h).idx();
        int f0 = c.mesh.face_handle(c.mesh.halfedge_handle(Mesh::EdgeHandle(e), 0)).idx();
        int re = r.map.rotation[e];
        Vec2 te = r.map.translation[e];
        if (from != f0) {  // crossing f1 → f0: the inverse u0 = Rot(−r)(u1 − t)
          te = -rotateQuarter(te, -re);
          re = -re;
        }
        trans = rotateQuarter(trans, re) + te;
        rot += re;
        h = c.mesh.opposite_halfedge_handle(crossed);
      } while (h != h0);
      int s = ((rot % 4) + 4) % 4;
      int expected = ((r.singularity[vh.idx()] % 4) + 4) % 4;
      ASSERT_EQ(s, expected) << "vertex " << vh.idx();
      Vec2 image = rotateQuarter(start, rot) + trans;
      EXPECT_LT((image - start).norm(), kExact) << "vertex " << vh.idx();
      if (expected == 0) EXPECT_EQ(trans, Vec2::Zero()) << "vertex " << vh.idx();
    }
  }
}

TEST(Parameterize, LowRankRoundingMatchesRefactorizingEveryStep) {
  // Fixing a rounded unknown moves the constrained minimizer by a multiple of the constrained
  // response w (a rank-one downdate of the constrained inverse); composing these updates over up to
  // refactor_every roundings must give the same map as a fresh factorization after each rounding.
  // Same decisions (same order, same integers) ⇒ same map up to the solves' rounding error, which is
  // ~cond(K)·1e-16·|uv| (see kExact). Two meshes with singularities keep the runtime small.
  int compared = 0;
  for (const Case& c : cases()) {
    if (c.name != "bob_small.obj" && c.name != "cat_head.obj") continue;
    SCOPED_TRACE(c.name);
    ParameterizeOptions fast, slow;
    fast.target_quads = slow.target_quads = 300;
    fast.refactor_every = 64;
    slow.refactor_every = 1;
    fast.stiffen_while_rounding = slow.stiffen_while_rounding = false;  // it is tied to the refactorizations
    fast.min_batch = slow.min_batch = 1 << 30;  // so are the batch attempts: single roundings only
    auto a = parameterize(c.mesh, c.geometry, c.cut, fast);
    auto b = parameterize(c.mesh, c.geometry, c.cut, slow);
    ASSERT_TRUE(a.status.ok() && b.status.ok());
    EXPECT_LT(a.solves, b.solves);  // the point of the low-rank updates
    double maxDiff = maxUvDifference(a.map, b.map);
    EXPECT_LT(maxDiff, kExact);
    ++compared;
  }
  EXPECT_GE(compared, 1);  // bob_small ships with the examples
}

TEST(Parameterize, FactorizationsAreFewPerRounding) {
  // One factorization up front, one per batch (and at most one more after an undone batch), at
  // most one per refactor_every single roundings, one final and the stiffening rounds (≤ 2 per
  // round, before and after rounding); every single rounding is one back-solve, every other
  // integer is rounded in a kept batch.
  int batched = 0;
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    ParameterizeOptions po;
    po.target_quads = 400;
    po.min_batch = 8;  // batch rounding on small meshes too (the default wants 32 well-separated integers)
    // One run: the relaxation restarts add their own runs' solves and back-solves (addParameterizeWork).
    po.iso_relaxation_rounds = po.rounding_relaxation_rounds = 0;
    auto r = parameterize(c.mesh, c.geometry, c.cut, po);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    int bound = 2 + r.backSolves / po.refactor_every + r.batches + r.rejectedBatches + 4 * po.stiffening_rounds;
    EXPECT_LE(r.solves, bound);
    EXPECT_EQ(r.backSolves + r.batchedRoundings, r.integerVariables);
    EXPECT_LE(r.rejectedBatches, r.batches);
    batched += r.batchedRoundings;
    EXPECT_LE(r.freeVariables, 2 * static_cast<int>(c.mesh.n_vertices()) + 2 * static_cast<int>(c.mesh.n_edges()));
  }
  // bob_small (in the examples) has 58 integers at 400 quads, spread over the mesh: batches must
  // take some (one factorization for them all).
  EXPECT_GT(batched, 0);
}

TEST(Parameterize, StiffeningUpdatesTheSystemInPlace) {
  // K = Pᵀ H P and b are linear in the faces' stiffness, so adding the changed faces' parts into K
  // (incremental_assembly) gives the system the sparse triple product gives, up to the order of the
  // sums (~1e-16 relative): the same decisions, the same map within kExact. Meshes whose map folds
  // exercise the stiffening (bob_small ships with the examples).
  int stiffened = 0;
  for (const Case& c : cases()) {
    if (c.name != "bob_small.obj" && c.name != "cat_head.obj") continue;
    SCOPED_TRACE(c.name);
    ParameterizeOptions inPlace, full;
    inPlace.target_quads = full.target_quads = 300;
    full.incremental_assembly = false;
    auto a = parameterize(c.mesh, c.geometry, c.cut, inPlace);
    auto b = parameterize(c.mesh, c.geometry, c.cut, full);
    ASSERT_TRUE(a.status.ok() && b.status.ok());
    EXPECT_EQ(a.solves, b.solves);
    EXPECT_EQ(a.stiffeningSolves, b.stiffeningSolves);
    stiffened += a.stiffeningSolves;
    ASSERT_EQ(a.map.uv.size(), b.map.uv.size());
    double maxDiff = maxUvDifference(a.map, b.map);
    EXPECT_LT(maxDiff, kExact);
  }
  EXPECT_GT(stiffened, 0);  // else the test compared nothing but one assembly
}

TEST(Parameterize, LowRankStiffeningMatchesRefactorizing) {
  // A stiffening round changes K by U D Uᵀ (U: the stiffened faces' rows of P), so re-solving with
  // the kept factor and Woodbury's correction solves the same system a fresh factorization does.
  // The low-rank solve is refined until its residual is within 4 of its rounding floor
  // ε‖|K||y| + |b|‖ (where a factorization's solve ends too: both backward stable), so the two maps
  // differ by at most cond(K)·(residuals)·|y| — with cond ≲ 1e8 (the gauge spring) and |uv| ≲ 1e3
  // that is kExact, and in practice far less. Same decisions (same fold counts) then follow. Meshes whose map folds
  // exercise the stiffening after rounding; wasm's one-column passes (trial_block = 1)
  // must give the same map as the native blocks.
  int lowRank = 0, compared = 0;
  double worst = 0;
  for (const Case& c : cases())
  for (long target : {300L, 600L}) {
    SCOPED_TRACE(c.name + " at " + std::to_string(target) + " quads");
    ParameterizeOptions on, off;
    on.target_quads = off.target_quads = target;
    on.iso_relaxation_rounds = off.iso_relaxation_rounds = 0;  // one run each: the work counts compare
    on.rounding_relaxation_rounds = off.rounding_relaxation_rounds = 0;
    off.low_rank_stiffening = false;
    auto a = parameterize(c.mesh, c.geometry, c.cut, on);
    auto b = parameterize(c.mesh, c.geometry, c.cut, off);
    ASSERT_TRUE(a.status.ok() && b.status.ok());
    EXPECT_EQ(b.lowRankSolves, 0);
    // Every low-rank re-solve (after rounding only) replaces one factorization.
    EXPECT_EQ(a.solves + a.lowRankSolves, b.solves);
    EXPECT_LE(a.lowRankResidual, 4.0);  // at most 4 rounding floors (else it factorizes)
    EXPECT_EQ(a.integerVariables, b.integerVariables);
    EXPECT_EQ(a.map.flippedFaces.size(), b.map.flippedFaces.size());
    ASSERT_EQ(a.map.uv.size(), b.map.uv.size());
    double maxDiff = maxUvDifference(a.map, b.map);
    EXPECT_LT(maxDiff, kExact);
    // wasm's path: V one column per forward pass (trial_block = 1), the same columns.
    ParameterizeOptions single = on;
    single.trial_block = 1;
    auto s1 = parameterize(c.mesh, c.geometry, c.cut, single);
    ASSERT_TRUE(s1.status.ok());
    EXPECT_EQ(s1.lowRankSolves, a.lowRankSolves);
    EXPECT_EQ(s1.lowRankColumns, a.lowRankColumns);
    ASSERT_EQ(s1.map.uv.size(), a.map.uv.size());
    maxDiff = std::max(maxDiff, maxUvDifference(a.map, s1.map));
    EXPECT_LT(maxDiff, kExact);
    worst = std::max(worst, maxDiff);
    std::printf("  %s at %ld quads: %d factorizations + %d low-rank (off: %d), residual %.2g, uv difference %.3g\n",
                c.name.c_str(), target, a.solves, a.lowRankSolves, b.solves, a.lowRankResidual, maxDiff);
    lowRank += a.lowRankSolves;
    ++compared;
  }
  std::printf("  low-rank stiffening: %d cases, %d low-rank re-solves, largest uv difference %.3g cells\n", compared,
              lowRank, worst);
  EXPECT_GT(lowRank, 0);  // else nothing was compared but factorizations
}

TEST(Parameterize, BlockedTrialSolvesAndNoDoubleResolveGiveTheSameMap) {
  // The work the reuse options save against 46e1b5e's path (trial_block = 1, resolve_after_rounding
  // on): when the rounded map folds, the stiffening's first solve replaces the final re-solve; block
  // and single back-solves solve the same systems. So: the same decisions and the same map within
  // kExact, with at most one factorization fewer, at the end.
  // Relaxation restarts are off (their runs would add their own solves).
  int blockSaved = 0, compared = 0;
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    ParameterizeOptions now, before;
    now.target_quads = before.target_quads = 300;
    now.iso_relaxation_rounds = before.iso_relaxation_rounds = 0;
    now.rounding_relaxation_rounds = before.rounding_relaxation_rounds = 0;
    now.trial_block = 16;
    before.trial_block = 1;
    before.resolve_after_rounding = true;
    // Low-rank stiffening changes which re-solves factorize (after the final re-solve the first
    // round may be low-rank); it is compared on its own in LowRankStiffeningMatchesRefactorizing.
    now.low_rank_stiffening = before.low_rank_stiffening = false;
    auto a = parameterize(c.mesh, c.geometry, c.cut, now);
    auto b = parameterize(c.mesh, c.geometry, c.cut, before);
    ASSERT_TRUE(a.status.ok() && b.status.ok());
    EXPECT_EQ(a.integerVariables, b.integerVariables);
    EXPECT_EQ(a.backSolves, b.backSolves);
    EXPECT_EQ(b.blockSolves, b.backSolves);  // one back-solve per single rounding
    EXPECT_LE(a.blockSolves, a.backSolves);
    // The final re-solve is saved when the rounded map folds (the stiffening re-solves first).
    const int savedFinal = b.solves - a.solves;
    EXPECT_TRUE(savedFinal == 0 || savedFinal == 1) << savedFinal;
    if (savedFinal == 1) EXPECT_GT(a.stiffeningSolves, 0);
    EXPECT_EQ(a.stiffeningSolves, b.stiffeningSolves);
    EXPECT_EQ(a.map.flippedFaces.size(), b.map.flippedFaces.size());
    ASSERT_EQ(a.map.uv.size(), b.map.uv.size());
    double maxDiff = maxUvDifference(a.map, b.map);
    EXPECT_LT(maxDiff, kExact);
    blockSaved += a.backSolves - a.blockSolves;
    ++compared;
  }
  std::printf("  blocked trial solves: %d cases, %d back-solve passes saved\n", compared, blockSaved);
  EXPECT_GT(blockSaved, 0);  // the blocks served several roundings
  EXPECT_GE(compared, 1);
}

TEST(Parameterize, BatchedRoundingGivesAnIntegerGridMapWithFewerSolves) {
  // Batches round many integers with one factorization, taking back the members in whose
  // neighbourhood the map folds more. The map must still be an integer-grid map (every integer
  // condition met exactly: kExact), with fewer back-solves than one at a time (bob_small and
  // cat_head have 20–30 singular vertices on 250–500 faces, the densest in the examples). The fold
  // counts are printed, not compared: the take-back guarantees only that no member's neighbourhood
  // folds more right after its batch, and the greedy roundings that follow may end either way
  // (bob_small with the crease rule of feature_curves.h: 7 folded faces batched, 6 one at a time).
  int compared = 0;
  for (const Case& c : cases()) {
    if (c.name != "bob_small.obj" && c.name != "cat_head.obj") continue;
    SCOPED_TRACE(c.name);
    ParameterizeOptions batched, single;
    batched.target_quads = single.target_quads = 300;
    batched.iso_relaxation_rounds = single.iso_relaxation_rounds = 0;
    batched.rounding_relaxation_rounds = single.rounding_relaxation_rounds = 0;
    batched.min_batch = 4;
    single.min_batch = 0;
    auto a = parameterize(c.mesh, c.geometry, c.cut, batched);
    auto b = parameterize(c.mesh, c.geometry, c.cut, single);
    ASSERT_TRUE(a.status.ok() && b.status.ok());
    std::printf("[parameterize] %s: batched %d in %d batches (%d taken back), %d back-solves, %zu folds; single %d back-solves, %zu folds\n",
                c.name.c_str(), a.batchedRoundings, a.batches, a.batchTakenBack, a.backSolves, a.map.flippedFaces.size(),
                b.backSolves, b.map.flippedFaces.size());
    EXPECT_EQ(a.unroundable, 0);
    EXPECT_LT(a.maxIntegerResidual, kExact);
    EXPECT_EQ(a.integerVariables, b.integerVariables);
    EXPECT_GT(a.batchedRoundings, 0);
    EXPECT_LT(a.backSolves, b.backSolves);
    EXPECT_EQ(a.backSolves + a.batchedRoundings, a.integerVariables);
    ++compared;
  }
  EXPECT_GE(compared, 1);
}

TEST(Parameterize, NoFoldsWhereAnExactGridExists) {
  // The cube with its axis frames and a flat plate with a constant frame: the continuous minimizer
  // is already a grid map (J = F⁻¹/h everywhere), so rounding moves nothing and no face folds.
  auto loaded = loadMeshFromFile(test::examplesDir() + "/cube.obj");
  ASSERT_TRUE(loaded.status.ok());
  auto geo = computeGeometry(loaded.mesh);
  ASSERT_TRUE(geo.status.ok());
  FrameField field;
  field.symmetry = 4;
  field.frame.resize(loaded.mesh.n_faces());
  field.angle.assign(loaded.mesh.n_faces(), 0);
  for (auto f : loaded.mesh.faces()) {
    int t = f.idx();
    const Vec3& n = geo.geometry.normal[t];
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    Vec3 a = Vec3::Unit((axis + 1) % 3), bb = n.cross(a);
    field.frame[t][0] = Vec2(a.dot(geo.geometry.e1[t]), a.dot(geo.geometry.e2[t]));
    field.frame[t][1] = Vec2(bb.dot(geo.geometry.e1[t]), bb.dot(geo.geometry.e2[t]));
  }
  auto cut = computeCutGraph(loaded.mesh, geo.geometry, field);
  ASSERT_TRUE(cut.status.ok());
  for (int k = 1; k <= 3; ++k) {
    ParameterizeOptions po;
    po.quad_size = 2.0 / k;
    auto r = parameterize(loaded.mesh, geo.geometry, cut.cut, po);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_TRUE(r.map.flippedFaces.empty()) << r.map.flippedFaces.size() << " folds, k = " << k;
    EXPECT_EQ(r.foldsBeforeRounding, 0);
    EXPECT_EQ(r.unroundable, 0);
    EXPECT_LT(r.energy, 1e-12);  // J = F⁻¹/h exactly: Eq. 9 vanishes up to rounding
  }
  for (const Case& c : cases())
    if (c.name == "flat_plate_holes.off") {
      ParameterizeOptions po;
      po.target_quads = 600;
      auto r = parameterize(c.mesh, c.geometry, c.cut, po);
      ASSERT_TRUE(r.status.ok()) << r.status.message;
      EXPECT_TRUE(r.map.flippedFaces.empty()) << r.map.flippedFaces.size() << " folds on flat_plate_holes";
    }
}

}  // namespace
}  // namespace mf

namespace mf {
namespace {

// A square [0,1]² of n×n cells creased by 90° along x = ½ (the right half folded up), so the
// crease is a feature curve, and a cross field turned by β = A·sin(πx̂)·sin(πy) away from the world
// axes (x̂ the unfolded coordinate): aligned with the boundary and with the crease's ends, turned
// by up to A in the middle of the crease. Not integrable (β varies along the crease), so a map that
// keeps the crease an iso-line has to shear a band beside it.
struct Creased {
  Mesh mesh;
  Geometry geometry;
  FrameField field;
};

Creased creasedSquare(int n, double A) {
  Creased c;
  c.mesh = test::flatGrid(n, 1.0);
  std::vector<Vec2> flat(c.mesh.n_vertices());
  for (auto vh : c.mesh.vertices()) {
    auto p = c.mesh.point(vh);
    flat[vh.idx()] = Vec2(p[0], p[1]);
    if (p[0] > 0.5) c.mesh.set_point(vh, Mesh::Point(0.5, p[1], p[0] - 0.5));
  }
  GeometryOptions go;
  go.feature_angle_deg = 30;
  auto geo = computeGeometry(c.mesh, go);
  EXPECT_TRUE(geo.status.ok());
  c.geometry = geo.geometry;
  c.field = test::axisAlignedField(c.mesh, c.geometry);
  for (auto f : c.mesh.faces()) {
    Vec2 centre(0, 0);
    for (auto v : c.mesh.fv_range(f)) centre += flat[v.idx()] / 3;
    const double beta = A * std::sin(kPi * centre.x()) * std::sin(kPi * centre.y());
    const Mat2 R = rotation(beta);
    // Turn the frame within the face plane: F ← F Rot(β) keeps it positively oriented.
    Mat2 F;
    F.col(0) = c.field.frame[f.idx()][0];
    F.col(1) = c.field.frame[f.idx()][1];
    F = F * R;
    c.field.frame[f.idx()] = {F.col(0), F.col(1)};
  }
  return c;
}

// Regression (Fig. 8 design on fandisk): with every feature edge an iso-line, a field that turns
// away from the curve folds the continuous map beside it; the relaxation frees those feature edges
// (boundaries stay) and the map then folds (far) fewer faces. Asserted: the relaxed map has fewer
// folds than the pinned one, the relaxation freed some feature edges and no boundary edge, and it
// does nothing on the untwisted field (exact grid, no fold).
TEST(Parameterize, FeatureIsoLinesThatFoldTheMapAreFreed) {
  Creased c = creasedSquare(24, 0.9);
  int features = 0;
  for (bool f : c.geometry.feature) features += f;
  ASSERT_GT(features, 0);
  auto cut = computeCutGraph(c.mesh, c.geometry, c.field);
  ASSERT_TRUE(cut.status.ok()) << cut.status.message;
  ParameterizeOptions pinned;
  pinned.target_quads = 64;
  pinned.iso_relaxation_rounds = pinned.rounding_relaxation_rounds = 0;
  ParameterizeOptions relaxed = pinned;
  relaxed.iso_relaxation_rounds = 3;
  relaxed.rounding_relaxation_rounds = 2;
  auto a = parameterize(c.mesh, c.geometry, cut.cut, pinned);
  auto b = parameterize(c.mesh, c.geometry, cut.cut, relaxed);
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  std::printf("creased square: pinned %d folds before rounding, %zu after; relaxed %d / %zu, %d feature edges freed\n",
              a.foldsBeforeRounding, a.map.flippedFaces.size(), b.foldsBeforeRounding, b.map.flippedFaces.size(),
              b.relaxedIsoLines);
  EXPECT_GT(a.foldsBeforeRounding, 0);
  EXPECT_LT(b.map.flippedFaces.size(), a.map.flippedFaces.size());
  EXPECT_GT(b.relaxedIsoLines, 0);
  EXPECT_LE(b.relaxedIsoLines, features);

  Creased straight = creasedSquare(24, 0.0);
  auto cs = computeCutGraph(straight.mesh, straight.geometry, straight.field);
  ASSERT_TRUE(cs.status.ok());
  auto s = parameterize(straight.mesh, straight.geometry, cs.cut, relaxed);
  ASSERT_TRUE(s.status.ok());
  EXPECT_EQ(s.relaxedIsoLines, 0);
  EXPECT_TRUE(s.map.flippedFaces.empty());
}

// The work cap (ParameterizeOptions::max_factorizations): the creased square's continuous map
// folds next to its curve, so the default frees the curve there and solves again (a restart); with
// a cap of 1 factorization the restart is skipped, the result says so, and the map is still an
// integer-grid map (every integer condition met exactly). On HEAD fdad0e3 (no cap) the restart ran
// whatever it cost: dragon's stage made 12 restarts and 479 factorizations and took 415 s.
TEST(Parameterize, WorkCapSkipsRestartsAndSaysSo) {
  Creased c = creasedSquare(24, 0.9);
  auto cut = computeCutGraph(c.mesh, c.geometry, c.field);
  ASSERT_TRUE(cut.status.ok()) << cut.status.message;
  ParameterizeOptions free;
  free.target_quads = 64;
  ParameterizeOptions capped = free;
  capped.max_factorizations = 1;
  auto a = parameterize(c.mesh, c.geometry, cut.cut, free);
  auto b = parameterize(c.mesh, c.geometry, cut.cut, capped);
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  EXPECT_GT(a.restarts, 0);
  EXPECT_FALSE(a.workCapped);
  EXPECT_EQ(b.restarts, 0);
  EXPECT_TRUE(b.workCapped);
  EXPECT_EQ(b.relaxedIsoLines, 0);
  EXPECT_GT(a.relaxedIsoLines, 0);
  EXPECT_EQ(b.unroundable, 0);
  EXPECT_LT(b.maxIntegerResidual, kExact);
}

// Deferring the equations among integers only (seam junctions) to the end of the elimination, shortest
// first, changes the basis of the free variables, not the constrained problem: the continuous
// minimizer (no rounding, no stiffening, no relaxation) is the same map. The tolerance is kExact
// (see its comment: the same SPD problem solved twice by direct factorizations), on the uv edge
// vectors of every face and on the energy.
TEST(Parameterize, DeferredIntegerEliminationGivesTheSameContinuousMap) {
  ASSERT_FALSE(cases().empty());
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    ParameterizeOptions inOrder;
    inOrder.target_quads = 400;
    inOrder.round_integers = false;
    inOrder.stiffening_rounds = 0;
    inOrder.iso_relaxation_rounds = inOrder.rounding_relaxation_rounds = 0;
    inOrder.defer_integer_constraints = false;
    ParameterizeOptions deferred = inOrder;
    deferred.defer_integer_constraints = true;
    auto a = parameterize(c.mesh, c.geometry, c.cut, inOrder);
    auto b = parameterize(c.mesh, c.geometry, c.cut, deferred);
    ASSERT_TRUE(a.status.ok()) << a.status.message;
    ASSERT_TRUE(b.status.ok()) << b.status.message;
    EXPECT_EQ(a.freeVariables, b.freeVariables);
    EXPECT_EQ(a.freeIntegers, b.freeIntegers);
    // Compared up to the gauge (a translation per chart, held only by the 1e-8 spring, so the
    // absolute positions carry that spring's conditioning): the uv edge vectors of every face.
    double worst = 0;
    for (std::size_t t = 0; t < a.map.uv.size(); ++t)
      for (int k = 1; k < 3; ++k)
        worst = std::max(worst, ((a.map.uv[t][k] - a.map.uv[t][0]) - (b.map.uv[t][k] - b.map.uv[t][0])).norm());
    EXPECT_LT(worst, kExact);
    EXPECT_NEAR(a.energy, b.energy, kExact * std::max(1.0, a.energy));
    std::printf("[defer] %s: P %ld -> %ld terms, longest %d -> %d, factor %ld -> %ld\n", c.name.c_str(), a.eliminationTerms,
                b.eliminationTerms, a.longestExpression, b.longestExpression, a.factorEntries, b.factorEntries);
  }
}

}  // namespace
}  // namespace mf
