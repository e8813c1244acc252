// parameterize: the seamless integer-grid parameterization of paper Eq. 9 (Sec. 5.1),
//     argmin_f ∫_M ‖df · F − I‖² dA,
// with MIQ transition functions across the cut graph (Bommes, Zimmer, Kobbelt 2009, "Mixed-Integer
// Quadrangulation") and greedy rounding of the integer unknowns: singular vertices' uv, seam
// translations, and the constant coordinate of every feature / boundary edge (integer iso-lines).
//
// Feature curves whose iso-line folds the continuous map are freed (iso_relaxation_rounds): a frame
// field of a customized metric need not be integrable (the metric is not flat away from the
// singularities — the paper's Sec. 6, after Myles & Zorin 2013), and where the free map would turn
// away from a curve, pinning it there folds the map widely (Fig. 8's design on fandisk: 876 faces of
// the continuous map folded with every feature an iso-line, 6 with none). The feature edges within
// a ring of the folded faces lose their iso-line and the map is solved again, at most that many
// times; boundaries always stay iso-lines. relaxedIsoLines counts the freed edges.
//
// Opposite singularity pairs closer than a grid cell are cancelled first (cancelSingularityPairs in
// cut_graph.h): rounding would put both on one integer point and collapse the faces between them.
//
// Unknowns: the uv of every wedge (a vertex's corners between two cut edges) and the translation t_e
// of every cut edge. The seams u_f1 = Rot(r_e·90°) u_f0 + t_e and the iso-lines are eliminated
// exactly (sparse Gaussian elimination with unit pivots, as MIQ does), which leaves one free
// variable per seam-equivalence class; the integer unknowns are kept free wherever a unit pivot on a
// continuous variable exists, so their integrality is implied by the free integers' (an integer
// combination of integers), and rounding one fixes one free variable. Eq. 9 then is a reduced SPD
// system K y = b, factorized once (SupernodalCholesky) up front and after every few dozen roundings.
// In between, each trial rounding of a variable i costs one back-solve z = K⁻¹e_i (natively solved
// for the next trial_block candidates at once, one pass over the factor): the response of
// the constrained minimizer to fixing y_i (a rank-one downdate of the constrained inverse, i.e. a
// Schur complement on the rounded variables) gives the exact new minimizer for both neighbouring
// integers, and the fold check is made on both before one is kept (after Bommes, Campen, Ebke,
// Alliez, Kobbelt 2013, "Integer-Grid Maps for Reliable Quad Meshing": a map with folded faces is no
// integer-grid map). Singular vertices are rounded first, then the rest closest-to-integer first
// (MIQ). When an integer class holds many unknowns (at least min_batch found), they are rounded in
// batches, one factorization per batch instead of one back-solve each: every member goes to its
// nearest integer, and the members in whose neighbourhood (the faces their value moves directly,
// grown by batch_separation_rings rings) the re-solved map folds more faces than before are taken
// back (one more factorization) and rounded one at a time, fold-aware, later. Folded (or collapsed,
// uv area below 1e-3 of the target) faces are stiffened and the rounded system re-solved (Bommes et
// al. 2009, Sec. 5); K and b are linear in the stiffness, so a stiffening adds the changed faces'
// parts into K's fixed pattern rather than forming PᵀHP again. A rounded map that folds is not
// solved afresh twice — once after the last rounding, once by the first stiffening round
// (resolve_after_rounding). (Undoing a stiffening round that folds more from a kept copy of the
// factor, instead of refactorizing, saved one more factorization on igea but changed hele_shaw's
// 4× density retry into a 224-face open hole; removed.) Whatever folds remain is reported in SeamlessMap::flippedFaces.
//
// Low-rank stiffening (low_rank_stiffening): a stiffening round changes K by U D Uᵀ, U the stiffened
// faces' rows of P (a few columns per face), so after rounding — where nothing solves with the factor
// afterwards — a round is re-solved with the kept factor and Woodbury's correction instead of a
// factorization, as long as the columns accumulated since the last one stay within
// low_rank_max_columns. (Before rounding the trial roundings would factorize the stiffened system
// anyway: igea at 5k quads, 9 factorizations + 2 low-rank re-solves against 10, 1.0 s CPU more.)
// Where the time goes, igea at 20k quads (268,700 unknowns, 17.4 GFlop and 19.9 M entries per
// factorization, ~0.75 s CPU on 2 threads): folds before rounding 57 → 23 → 13 → 16 (undone), one
// factorization each (as low-rank re-solves their changes would need 334, 100 and 142 columns;
// 142 cost 3.2 s CPU, above the two factorizations they would save), 2 refactorizations while
// rounding (refactor_every), then the rounded map's folds 7 → 2 → 1 → 1 → 0: the first re-solve is
// the factorization the end of rounding needs anyway, the other three are low-rank (26, 6 and 12
// new columns, 0.25 + 0.08 + 0.10 s CPU against ~0.7 s each): 11 → 8 factorizations, the map within
// 1.5e-12 of a cell of the refactorized one, the same quads. A column costs ~7 ms CPU (mostly its
// forward pass through the dense top of the factor, one thread), a factorization ~100 columns' CPU
// but, on its 2 threads, ~55 columns' wall time: so the cap is 64.
//
// Work cap (max_factorizations): on a scan with ~1,000 singularities (dragon) the cut graph is a
// tree whose seam translations are sums over whole subtrees of cones (Kirchhoff at its junctions),
// so wedge coordinates along a seam near the root depend on ~1,000 free integers, K holds a dense
// block and every factorization, assembly and back-solve is dear (dragon: 2 GFlop per factorization
// on 25k unknowns). The restarts (iso relaxation, rounding relaxation) and the density retries
// then repeat the whole run; a restart or retry that would take the factorizations past the cap
// is skipped and ParameterizeResult::workCapped (QuadrangulateResult::workCapped) says so.
#pragma once
#include <optional>
#include <vector>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/cut_graph.h"
#include "core/quads/seamless_map.h"

namespace mf {

struct ParameterizeOptions {
  std::optional<long> target_quads;   // global density: about this many quads
  std::optional<double> quad_size;    // or: grid spacing h multiplying the frame (world units for a unit frame)
  long default_faces_per_quad = 5;    // neither given: #quads ≈ #faces / this (the paper's Table 1 ratio) ...
  long default_min_quads = 100;       // ... but at least this many (a 48-triangle cube still gets a grid)
  bool align_features = true;         // feature and boundary edges become integer iso-lines
  int iso_relaxation_rounds = 3;      // continuous map folded next to a feature curve: free those feature edges
                                      // from their iso-line and re-solve, at most this many times (0: off)
  int rounding_relaxation_rounds = 2; // the rounded map folds next to a feature curve: free those edges (2 rings) and
                                      // solve and round again, kept when it folds fewer faces; at most this many times
  std::vector<char> free_feature_edges;  // #E (or empty): feature edges never made iso-lines (boundaries always are)
  bool round_integers = true;         // false: the continuous seamless map only (no integer-grid map; diagnostics)
  int stiffening_rounds = 6;          // re-solves with folded faces stiffened (before and after rounding)
  int max_fold_aware_solves = 1 << 30;  // fold-checked trial roundings; past it, rounding is plain greedy
  int refactor_every = 32;            // roundings between two factorizations of the reduced system (≥ 1)
  bool stiffen_while_rounding = true; // at each of those factorizations, stiffen the faces folded so far
  double cancel_pairs_within = 1.0;   // opposite singularities closer than this many grid cells (along edges) cancel (0: off)
  double batch_threshold = 0.5;       // open integers this close to an integer may be rounded together (one factorization)
  int min_batch = 64;                 // batch when at least this many are found (0: off — one at a time, low-rank update,
                                      // as before); below it the back-solves cost less than a batch's two factorizations
                                      // (mid meshes, 100–200 integers: no gain and more take-backs at 32)
  int batch_separation_rings = 3;     // face rings around a batch member's footprint that no other member may touch
  bool batch_overlap_seams = true;    // seam translations (their footprints meet where seams do) batch with overlapping
                                      // neighbourhoods; a fold is then blamed on every member whose neighbourhood holds it
  int batch_max_footprint = 1024;     // integers moving more faces directly (a long seam's translation moves a band) are
                                      // never batched: a fold anywhere along it would take it back
  bool incremental_assembly = true;   // stiffening adds the changed faces into the reduced system (false: the
                                      // sparse triple product PᵀHP again each time, as before; same system)
  bool defer_integer_constraints = false;  // eliminate the equations among integers only (seam junctions) last, shortest
                                      // first. Same continuous map; dragon: nnz(P) −21 %, factor −16 %, but the
                                      // longest expression stays ~1,000 terms (a tree's Kirchhoff sums), and the
                                      // other free basis changes greedy rounding (spot then misses a curve): off
  int max_factorizations = 160;       // work cap: numeric factorizations over this call's restarts (quadrangulate: and its
                                      // density retries); a restart or retry is skipped once it would exceed it
                                      // (regular meshes use 15–45; a scan whose seams couple densely, dragon, hundreds)
#ifdef __EMSCRIPTEN__
  int trial_block = 1;                // wasm: solveMany's products are Eigen's scalar ones there (not measured)
#else
  int trial_block = 16;               // trial roundings' responses K⁻¹e_i solved together, this many per pass over the
                                      // factor (solveMany, for the next open candidates; 1: one back-solve each, as
                                      // before). igea 20k quads: 130 responses in 12 passes, 1.30 s CPU, against 86
                                      // single back-solves, 1.67 s (one pass of 16 unit vectors ≈ 4.3 ms a column, one
                                      // back-solve 8.2 ms, on a 160k-unknown grid). A block's two halves of columns
                                      // on two threads (bitwise the same) were slower: each reads the whole factor,
                                      // and a pass is bound by that read (igea 20k, 3 pairs: stage 8.9 → 9.2 s)
#endif
  bool resolve_after_rounding = false;  // after the last rounding, factorize once more even when the stiffening that
                                      // follows (the map folds) starts with a factorization (true: as before; same map)
  int threads = 2;                    // factorization threads (CholeskyOptions::threads; 1 in the single-threaded wasm module); same result on any
  bool low_rank_stiffening = true;    // a stiffening round re-solves with the kept factor and a Woodbury correction for the
                                      // stiffened faces (K changes by U D Uᵀ, U = those faces' rows of P) instead of
                                      // factorizing (false: one factorization per round, as before; same map up to rounding)
  int low_rank_max_columns = 64;      // refactorize instead once U would have more columns than this (accumulated since the
                                      // last factorization); see the header comment for the measurements
};

// What became of a feature / boundary edge (ParameterizeResult::curveEdgeState).
constexpr char kCurveEdgeIsoLine = 0;  // an integer iso-line (also: not a curve edge)
constexpr char kCurveEdgeDropped = 1;  // left off: with another curve edge of a face on the same coordinate it collapses the face
constexpr char kCurveEdgeFreed = 2;    // freed: pinning it folded the map (iso / rounding relaxation)

struct ParameterizeResult {
  Status status;
  SeamlessMap map;
  double gridSpacing = 0;       // h: uv = F⁻¹ x / h
  double energy = 0;            // Eq. 9 after rounding, divided by the total area
  int integerVariables = 0;     // integer conditions imposed
  int unroundable = 0;          // integer conditions that could not be met (left continuous)
  int foldingRoundings = 0;     // roundings kept although both neighbouring integers fold faces
  int droppedIsoLines = 0;      // feature / boundary edges not made iso-lines (they would collapse a face)
  int relaxedIsoLines = 0;      // feature edges freed from their iso-line because the continuous map folded there
  std::vector<char> curveEdgeState;  // #E: kCurveEdgeIsoLine (or not a curve edge), kCurveEdgeDropped, kCurveEdgeFreed
  int solves = 0;               // numeric factorizations of the reduced system (the expensive solves)
  int backSolves = 0;           // trial responses K⁻¹e_i used (one per single rounding)
  int blockSolves = 0;          // passes over the factor that solved them (trial_block at a time; = backSolves with 1)
  int batches = 0;              // batch roundings tried (each one factorization)
  int rejectedBatches = 0;      // of them, partly undone (members whose neighbourhood folded more: one more factorization)
  int batchTakenBack = 0;       // integers taken back out of batches (then rounded one at a time)
  int batchedRoundings = 0;     // integers rounded in kept batches (the rest: one back-solve each)
  int freeVariables = 0;        // unknowns left after eliminating the seams and iso-lines
  int freeIntegers = 0;         // of them, integer unknowns (each rounding fixes one)
  int foldsBeforeRounding = 0;  // faces with det J <= 0 in the continuous (unrounded) solution
  int cancelledSingularityPairs = 0;  // opposite singularity pairs cancelled (cancel_pairs_within)
  VertexData<int> singularity;  // the singularities the map has (the cut's, less the cancelled pairs)
  double maxIntegerResidual = 0;  // largest distance of an integer condition from its integer after rounding
  double seconds = 0;
  double factorizeSeconds = 0;  // of them: in the factorizations and their solves
  double trialSeconds = 0;      // in the single roundings' back-solves and fold checks
  double assembleSeconds = 0;   // in assembling the reduced system (P^T H P)
  // Where the work went (summed over the restarts, like solves and seconds):
  int analyses = 0;             // symbolic analyses (fill-reducing orderings) of the reduced system
  int stiffeningSolves = 0;     // of solves: re-solves with folded faces stiffened
  int restarts = 0;             // runs from scratch because iso-lines were freed (iso / rounding relaxation)
  int foldChecks = 0;           // fold counts over the whole map (trial roundings, re-solves)
  double eliminateSeconds = 0;  // in eliminating the seams and iso-lines (x = P y)
  double analyzeSeconds = 0;    // of factorizeSeconds: in the symbolic analyses
  double foldCheckSeconds = 0;  // of the time: in the fold counts
  // Size of the reduced system (of the kept run; the factor of its last analysis):
  long eliminationTerms = 0;    // nnz(P) of x = P y (wedge uv in terms of the free variables)
  int longestExpression = 0;    // most free variables one wedge coordinate depends on (a row of P)
  long systemNonZeros = 0;      // nnz(K), K = Pᵀ H P (both triangles)
  long factorEntries = 0;       // nnz(L) of K's Cholesky factor
  double factorFlops = 0;       // its multiply-adds (SupernodalCholesky::factorFlops)
  int isoLineEdges = 0;         // feature / boundary edges made integer iso-lines
  bool workCapped = false;      // a restart was skipped by ParameterizeOptions::max_factorizations
  int lowRankSolves = 0;        // stiffening re-solves made with the kept factor and a Woodbury correction (not in solves)
  int lowRankColumns = 0;       // columns A⁻¹U solved for them (new stiffened wedge coordinates, summed)
  double lowRankSeconds = 0;    // of the time: in those re-solves (their passes over the factor and the small system)
  double lowRankResidual = 0;   // largest residual ‖r − K y‖ of a low-rank re-solve (after its refinement) in units of its
                                // rounding floor ε‖|K||y| + |b|‖ (what evaluating it may err by; accepted up to 4)
};

ParameterizeResult parameterize(const Mesh& mesh, const Geometry& geometry, const CutGraph& cut,
                                const ParameterizeOptions& options, const ProgressCallback& progress = {});

// Adds the work counters and timings of `from` (solves, back-solves, analyses, restarts, fold checks and
// the *Seconds parts, not `seconds` itself) to `into`: the work of a run whose result was not kept.
void addParameterizeWork(ParameterizeResult& into, const ParameterizeResult& from);

}  // namespace mf
