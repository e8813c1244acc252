// buildMetricConstraints: paper Sec. 2.2 → Sec. 3.1 (see metric_constraints.h for the mapping).
#include "core/metric/metric_constraints.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>

#include "core/common/text.h"
#include "core/metric/metric.h"

namespace mf {
namespace {

// A projected direction shorter than this (relative to the 3D vector) is (anti)parallel to the face
// normal and has no meaningful in-plane direction.
constexpr double kMinProjectedRel = 1e-6;
// Two directions whose in-plane sine is below this cannot define a frame (F singular).
constexpr double kMinFrameSine = 1e-6;
// Two fully determining targets closer than this (Frobenius, in log space) are the same request.
constexpr double kSameTargetTol = 1e-9;
// E_Ac's finite difference ∂_n f ≈ (f(t_n) − f(t)) / h_n uses the neighbour whose unfolded centroid
// offset o makes the smallest angle with n, and only if that angle is at most 60° (cos ≥ 0.5).
// Writing o = h_n n + s d, the difference quotient is ∂_n f + (s/h_n) ∂_d f + O(|o|): the bound keeps
// the tangential leak |s/h_n| ≤ tan 60° and the term's weight 1/h_n² ≤ 4/|o|². Without it a
// neighbour lying almost along the curve gives h_n → 0 and a term of unbounded stiffness (fandisk's
// feature strips had h_n = 1.5e-6 against |o| ~ 3e-2, a weight 4e11, which stalled Gauss–Newton);
// such a face keeps its continuity term and loses only the rate term.
constexpr double kCurveNeighbourMinCos = 0.5;

Vec2 toFace(const Geometry& g, int t, const Vec3& v) { return {v.dot(g.e1[t]), v.dot(g.e2[t])}; }

Vec2 rot90(const Vec2& v) { return {-v.y(), v.x()}; }

Vec3 point(const Mesh& mesh, OpenMesh::VertexHandle v) {
  const auto& p = mesh.point(v);
  return {p[0], p[1], p[2]};
}

std::string num(double x) { return formatNumber(x); }

// Projects a world direction onto face t, unit in ḡ. Empty when it is normal to the face.
std::optional<Vec2> projectDirection(const Geometry& g, int t, const Vec3& d) {
  const double n3 = d.norm();
  if (!(n3 > 0) || !std::isfinite(n3)) return std::nullopt;
  const Vec2 p = toFace(g, t, d);
  if (!(p.norm() > kMinProjectedRel * n3)) return std::nullopt;
  return p.normalized();
}

double cosOfSymmetryAngle(int k, int N) {
  // cos 2kπ/N, exactly 0 for the orthogonal case (4k ≡ N mod 2N) so N = 4 stays linear-exact.
  if ((4 * k - N) % (2 * N) == 0 || (4 * k + N) % (2 * N) == 0) return 0;
  return std::cos(2 * kPi * k / N);
}

// 𝔤 = ln(F⁻ᵀ C F⁻¹) (Sec. 3.3, Eq. 10 with C's off-diagonal cos 2kπ/N). Empty if F is singular.
std::optional<Mat2> frameLogTarget(const Vec2& d1, double l1, const Vec2& d2, double l2, double c,
                                   Mat2* Fout) {
  Mat2 F;
  F.col(0) = l1 * d1;
  F.col(1) = l2 * d2;
  const double sine = std::abs(d1.x() * d2.y() - d1.y() * d2.x());
  if (!(sine > kMinFrameSine)) return std::nullopt;
  Mat2 C;
  C << 1, c, c, 1;
  const Mat2 Finv = F.inverse();
  Mat2 g = Finv.transpose() * C * Finv;
  g = 0.5 * (g + g.transpose());
  const Mat2 L = logSym(g);
  if (L.hasNaN()) return std::nullopt;
  if (Fout) *Fout = F;
  return L;
}

struct FullTarget {  // a fully determining request on one face
  Mat2 logG;
  std::string source;
  bool automatic = false;
};

// Eq. 4's κ along one curve, per position i of fc.halfedges (the same value for both sides of the edge).
//
// Eq. 4 is the chord–sagitta relation of a circle of radius 1/|κ|: a chord of length l deviates from
// the arc by ε = 1/|κ| − √(1/κ² − l²/4), i.e. l = 2√(ε(2/|κ| − ε)) (Alliez et al. 2003's Hausdorff
// tolerance). The error is measured in space (the surface on either side sees the same chord), so
// the κ that bounds it is the curvature of the feature as a space curve, averaged over the arc that
// the chord spans, not one joint's turning on one side:
//   κ_i = Σ_j τ_j / Σ_j s_j over the joints j (curve vertices that are not corners) within arc
//         length l_i/2 of edge i's midpoint (always the two joints of edge i itself), τ_j the turning
//         angle of the polyline in space at j, s_j the mean length of its two edges, and l_i Eq. 4's
//         length for that κ (clamped): the window and the length are iterated together
//         (kChordIterations passes from the two-joint window).
// Why not SizingCurvature::SideGeodesic (Geometry::curveKappa, one joint, each side): on a crease the
// geodesic curvatures of the two sides differ (a rim between a flat cap and a cylinder is curved in
// the cap and a geodesic of the cylinder), so the two sizing constraints on one edge asked for
// different lengths along the same tangent d — on fandisk for 51 % of the 695 feature edges by more than
// a factor 2 — while E_Ac's continuity term asks ln|d|²_g to agree across the curve; no metric meets
// both. A joint of an open curve is never at a corner (corners end curves), and an edge without
// joints (one edge between two corners) is straight: κ = 0.
// Measured S_δ (bench_metric --auto …,sizing; Eq. 7's P), per-side geodesic → chord (two-joint
// window only, kChordIterations = 1, in brackets): fandisk 39.8 → 25.5 (26.7) %, camelhead 24.9 → 15.0
// (15.0), spot 22.2 → 9.26 (9.26), lilium 30.4 → 26.5 (27.4), cat_head 36.9 → 15.4 (15.4), hele_shaw
// 44.7 (not converged at 50) → 41.1 (41.3), flat_plate_holes 38.6 → 38.5 (38.6); the capped
// cylinder of feature_sizing_test.cpp 35.6 → < 0.001 %. Most of it is the one value for both
// sides; the window adds about a point where curvature varies along a curve.
constexpr int kChordIterations = 4;

// Corner sectors: the fan of faces around a curve vertex between two consecutive curve edges (feature
// or boundary: the parameterization makes both integer iso-lines). The quads must turn there by a
// whole number of quarter turns, at least one. The cross field, smooth in g, turns by the sector's
// g-angle rounded to quarter turns: none below 45°, and the two curves then fold onto one iso-line
// (dropped or freed there: the quads cut the tip off). The paper keeps acute corners with "double
// constraints where features intersect" (Fig. 15–16); here their angle part (Eq. 1) asks the two edge
// directions, unfolded around the vertex into each face of the sector, to be g-orthogonal (E_K).
//  - Only sectors of [kCornerSectorMinDeg, kCornerSectorMaxDeg): above 45° the field already turns a
//    quarter turn. Below 10° the sector is a sliver between two edges of one jagged line (camelhead's
//    mouth: 0.6–2.5°, single faces), not a corner: 90° there takes ~100:1 anisotropy, and it doubled
//    camelhead's quads (4,217 → 8,469) and its time (1.0 → 10 s).
//  - Only where kCornerSectorMinCurves or more curve edges meet. Where one curve turns back (fandisk's
//    22° hairpin, one face beside a 357° sector) the right angle made the web's Fig. 8 design (features
//    at 30°, 800 quads) repair 87 quads instead of 29; the two sides keep sharing one iso-line there.
//  - Only with autos.curvature, whose frames hold g on the faces around. Without them nothing near
//    the corner says what g is, and the smoothness keeps g one constant metric over the region
//    between the curves: on two flat 30° pages hinged at a crease (corner_sector_test's mesh) each
//    page opened to 90° at the apex and its two 75° corners closed to 45° (a flat triangle's angles
//    sum to 180°), and the quads had 6 (200 quads) to 27 (800) curve gaps, and at 32 rows a remesh,
//    instead of 1 gap at the apex. With the curvature design the same pages have no gap and no
//    repair (30° apex; 200 and 800 quads; 16 and 32 rows).
//  - Measured (CLI, --auto curvature,features,boundary): bob_small's tail tip (three creases, sectors
//    36°, 42°, 116°) had field index 3/4 (two creases on one iso-line); with E_K the sectors are
//    88–89° in g and the index is 1/4, a valence-3 tip, and at 1,000 and 3,000 quads every curve is
//    on quad edges (before: 4 gaps over 5 edges at either density). cat_head (20°, 38°): curve gaps
//    46 → 33 % of the curve length. Of the other shared meshes only dragon has such sectors (6
//    faces, on its raw scan; the denoised field it keeps has none, and its quads are unchanged).
constexpr double kCornerSectorMinDeg = 10;
constexpr double kCornerSectorMaxDeg = 45;
constexpr int kCornerSectorMinCurves = 3;

std::vector<double> chordCurvature(const Mesh& mesh, const FeatureCurve& fc, double eps, double sMin, double sMax) {
  const int n = static_cast<int>(fc.halfedges.size());
  std::vector<double> kappa(n, 0.0);
  if (n < 2) return kappa;
  std::vector<Vec3> u(n);
  std::vector<double> len(n);
  for (int k = 0; k < n; ++k) {
    const auto h = mesh.halfedge_handle(fc.halfedges[k]);
    const Vec3 v = point(mesh, mesh.to_vertex_handle(h)) - point(mesh, mesh.from_vertex_handle(h));
    len[k] = v.norm();
    u[k] = len[k] > 0 ? Vec3(v / len[k]) : Vec3::Zero();
  }
  // Joint j between edge j and edge j+1 (closed: j = n−1 joins edge n−1 and edge 0).
  const int nJ = fc.closed ? n : n - 1;
  std::vector<double> tau(nJ), share(nJ), at(nJ);  // turning, arc share, arc position of the joint
  std::vector<double> start(n + 1, 0.0);              // arc position of edge k's start
  for (int k = 0; k < n; ++k) start[k + 1] = start[k] + len[k];
  const double total = start[n];
  for (int j = 0; j < nJ; ++j) {
    const Vec3& a = u[j];
    const Vec3& b = u[(j + 1) % n];
    tau[j] = std::atan2(a.cross(b).norm(), a.dot(b));
    share[j] = 0.5 * (len[j] + len[(j + 1) % n]);
    at[j] = start[j + 1];
  }
  auto lengthOf = [&](double k) {
    const double ak = std::abs(k);
    double l = sMax;
    if (ak > 0) {
      const double inner = eps * (2 / ak - eps);
      l = inner > 0 ? 2 * std::sqrt(inner) : sMin;
    }
    return std::clamp(l, sMin, sMax);
  };
  // The joints in edge i's window, in increasing j (the order of the sums, so the result does not
  // depend on how they were found): those with arc distance ≤ half from the edge's midpoint, found
  // by bisection on the sorted joint positions (at[j] increases with j), and edge i's own joints.
  // A window is a few chords long, so the cost is O(n log n + Σ window) per curve, not O(n · joints).
  std::vector<int> window;
  auto collect = [&](int i, double mid, double half) {
    window.clear();
    auto within = [&](int j) {
      double dist = std::abs(at[j] - mid);
      if (fc.closed) dist = std::min(dist, total - dist);
      return dist <= half;
    };
    auto addRange = [&](double lo, double hi) {  // candidates with at ∈ [lo, hi], widened by a rounding margin
      const double margin = 1e-12 * (total + std::abs(mid) + half);
      auto first = std::lower_bound(at.begin(), at.end(), lo - margin);
      auto last = std::upper_bound(at.begin(), at.end(), hi + margin);
      for (auto it = first; it < last; ++it) window.push_back(static_cast<int>(it - at.begin()));
    };
    if (fc.closed && 2 * half >= total) {
      for (int j = 0; j < nJ; ++j) window.push_back(j);
    } else {
      addRange(mid - half, mid + half);
      if (fc.closed) {  // the window wrapped past either end of the arc parameter
        addRange(mid - half + total, mid + half + total);
        addRange(mid - half - total, mid + half - total);
      }
    }
    if (i < nJ) window.push_back(i);                  // the joint at edge i's end
    if (i > 0) window.push_back(i - 1);               // … and at its start
    else if (fc.closed) window.push_back(nJ - 1);
    std::sort(window.begin(), window.end());
    window.erase(std::unique(window.begin(), window.end()), window.end());
    const int own0 = i < nJ ? i : -1, own1 = i > 0 ? i - 1 : (fc.closed ? nJ - 1 : -1);
    window.erase(std::remove_if(window.begin(), window.end(),
                                [&](int j) { return j != own0 && j != own1 && !within(j); }),
                 window.end());
  };
  for (int i = 0; i < n; ++i) {
    const double mid = 0.5 * (start[i] + start[i + 1]);
    double half = 0;  // window half-width beyond edge i's own two joints
    double k = 0;
    for (int pass = 0; pass < kChordIterations; ++pass) {
      collect(i, mid, half);
      double sumTau = 0, sumShare = 0;
      for (int j : window) {
        sumTau += tau[j];
        sumShare += share[j];
      }
      const double kNew = sumShare > 0 ? sumTau / sumShare : 0.0;
      const double halfNew = 0.5 * lengthOf(kNew);
      k = kNew;
      if (halfNew == half) break;
      half = halfNew;
    }
    kappa[i] = k;
  }
  return kappa;
}

}  // namespace

Vec2 unfoldedCentroidOffset(const Mesh& mesh, const Geometry& g, int t, int e) {
  const auto eh = mesh.edge_handle(e);
  const auto h0 = mesh.halfedge_handle(eh, 0);
  const Vec3 m = 0.5 * (point(mesh, mesh.from_vertex_handle(h0)) + point(mesh, mesh.to_vertex_handle(h0)));
  const int f0 = mesh.face_handle(h0).idx();
  const int f1 = mesh.face_handle(mesh.halfedge_handle(eh, 1)).idx();
  const int j = (f0 == t) ? f1 : f0;
  const Vec2 toMid = toFace(g, t, m - g.centroid[t]);
  if (j < 0) return toMid;
  const Vec2 fromMid = toFace(g, j, g.centroid[j] - m);  // in B̄_j
  const double phiJtoT = transportAngle(mesh, g.thetaBar, e, j);
  return toMid + rotation(phiJtoT) * fromMid;
}

MetricConstraintsResult buildMetricConstraints(const Mesh& mesh, const Geometry& geometry,
                                               const Design& design,
                                               const MetricConstraintOptions& options) {
  MetricConstraintsResult res;
  try {
    MetricConstraints& mc = res.constraints;
    const int nF = static_cast<int>(mesh.n_faces());
    const int nE = static_cast<int>(mesh.n_edges());
    if (static_cast<int>(geometry.area.size()) != nF || static_cast<int>(geometry.thetaBar.size()) != nE) {
      res.status = Status::invalid("metric constraints: geometry does not match the mesh");
      return res;
    }
    const DesignParameters& P = design.params;
    mc.lambda_star = P.lambda_star;
    mc.omega_c = P.omega_c;
    mc.w_s = P.w_s;
    mc.w_d = P.w_d;
    mc.w_c = P.w_c;
    mc.w_perp = P.w_perp;
    mc.symmetry = options.symmetry > 0 ? options.symmetry : P.symmetry;
    const int N = mc.symmetry;
    if (N < 1) {
      res.status = Status::invalid("params.symmetry: must be >= 1, got " + std::to_string(N));
      return res;
    }
    const double cosPair = cosOfSymmetryAngle(1, N);
    auto bad = [&](const std::string& m) {
      res.status = Status::invalid(m);
      return res;
    };
    auto checkFace = [&](int f, const std::string& what) {
      return f >= 0 && f < nF ? std::string() : what + ".face: " + std::to_string(f) +
                                                    " is not a face (mesh has " + std::to_string(nF) + ")";
    };

    const double diag = geometry.bboxDiagonal > 0 ? geometry.bboxDiagonal : 1.0;
    const AutoConstraints& A = design.autos;
    const double sMin = A.s_min.value_or(kDefaultSMinRel * diag);
    const double sMax = A.s_max.value_or(kDefaultSMaxRel * diag);
    if (!(sMin > 0) || !(sMax >= sMin) || !std::isfinite(sMax))
      return bad("autos.s_min/s_max: need 0 < s_min <= s_max, got [" + num(sMin) + ", " + num(sMax) + "]");

    // ---- fully determining user requests (scales, frames, direction pairs with lengths) ----
    std::map<int, FullTarget> full;
    auto addFull = [&](int t, const Mat2& L, const std::string& src) -> std::string {
      auto it = full.find(t);
      if (it != full.end()) {
        if ((it->second.logG - L).norm() > kSameTargetTol)
          return "conflicting constraints on face " + std::to_string(t) + ": " + it->second.source + " and " + src +
                 " ask for different metrics";
        return {};
      }
      full[t] = FullTarget{L, src, false};
      return {};
    };

    for (size_t i = 0; i < design.scales.size(); ++i) {
      const ScaleConstraint& sc = design.scales[i];
      const std::string src = "scales[" + std::to_string(i) + "]";
      if (!(sc.s > 0) || !std::isfinite(sc.s)) return bad(src + ".s: must be a positive number, got " + num(sc.s));
      for (int t : sc.faces) {
        if (auto e = checkFace(t, src); !e.empty()) return bad(e);
        if (auto e = addFull(t, -2 * std::log(sc.s) * Mat2::Identity(), src); !e.empty()) return bad(e);
        mc.scales.push_back({t, sc.s, src});
      }
    }
    for (size_t i = 0; i < design.frames.size(); ++i) {
      const FramePrimitive& fp = design.frames[i];
      const std::string src = "frames[" + std::to_string(i) + "]";
      if (auto e = checkFace(fp.face, src); !e.empty()) return bad(e);
      if (!(fp.l1 > 0) || !(fp.l2 > 0) || !std::isfinite(fp.l1) || !std::isfinite(fp.l2))
        return bad(src + ": lengths l1, l2 must be positive");
      // The same range as a direction's length (below): beyond it log g leaves what the solve and
      // the frame construction resolve, and the failure would surface under a wrong name.
      constexpr double kMinFrameLength = 1e-6, kMaxFrameLength = 1e3;
      for (const auto& [key, l] : {std::pair<const char*, double>{"l1", fp.l1}, {"l2", fp.l2}})
        if (!(l >= kMinFrameLength && l <= kMaxFrameLength))
          return bad(src + "." + key + ": " + num(l) + " is out of range [" + num(kMinFrameLength) + ", " +
                     num(kMaxFrameLength) + "] (world units): rescale the mesh or the lengths");
      const auto d1 = projectDirection(geometry, fp.face, fp.d1);
      const auto d2 = projectDirection(geometry, fp.face, fp.d2);
      if (!d1 || !d2) return bad(src + ": a direction is zero or normal to face " + std::to_string(fp.face));
      LogTarget lt;
      const auto L = frameLogTarget(*d1, fp.l1, *d2, fp.l2, cosOfSymmetryAngle(fp.k, N), &lt.F);
      if (!L) return bad(src + ": d1 and d2 are parallel on face " + std::to_string(fp.face) + " (no frame)");
      if (auto e = addFull(fp.face, *L, src); !e.empty()) return bad(e);
      lt.face = fp.face;
      lt.logG = *L;
      lt.cosAngle = cosOfSymmetryAngle(fp.k, N);
      lt.source = src;
      mc.doubles.push_back(lt);
    }

    // ---- direction primitives grouped per face ----
    std::map<int, std::vector<int>> dirsByFace;
    for (size_t i = 0; i < design.directions.size(); ++i) {
      const DirectionPrimitive& dp = design.directions[i];
      const std::string src = "directions[" + std::to_string(i) + "]";
      if (auto e = checkFace(dp.face, src); !e.empty()) return bad(e);
      if (dp.length && (!(*dp.length > 0) || !std::isfinite(*dp.length)))
        return bad(src + ".length: must be positive, got " + num(*dp.length));
      // Measured on bob_small with Sec. 3.3's cosine-law penalty (LengthPenalty::CosineLaw), which
      // saturates as 1/l² → 0 next to |d|²_g = 1 (d is a unit world vector and g starts at I):
      // l = 1e3 is met to 1e-6 %, l = 1e4 left g untouched while reporting "converged" (100 %
      // size deviation); l = 1e-150 overflowed the metric. The Log and Hybrid penalties do not
      // saturate so, but the range stays: it is what every penalty meets. Refuse what cannot be met.
      constexpr double kMinLength = 1e-6, kMaxLength = 1e3;
      if (dp.length && !(*dp.length >= kMinLength && *dp.length <= kMaxLength))
        return bad(src + ".length: " + num(*dp.length) + " is out of range [" + num(kMinLength) + ", " + num(kMaxLength) +
                   "] (world units): the metric solve cannot meet a length this far from the unit; rescale the mesh or the lengths");
      if (!projectDirection(geometry, dp.face, dp.direction))
        return bad(src + ".direction: zero or normal to face " + std::to_string(dp.face));
      dirsByFace[dp.face].push_back(static_cast<int>(i));
    }
    for (const auto& [t, ids] : dirsByFace) {
      auto name = [&](int i) { return "directions[" + std::to_string(i) + "]"; };
      if (ids.size() > 2)
        return bad("conflicting constraints on face " + std::to_string(t) + ": " + name(ids[0]) + ", " + name(ids[1]) +
                   " and " + name(ids[2]) + " (at most two directions per face)");
      const DirectionPrimitive& a = design.directions[ids[0]];
      const Vec2 da = *projectDirection(geometry, t, a.direction);
      if (ids.size() == 1) {
        if (a.length) mc.lengths.push_back({t, da, *a.length, name(ids[0])});
        continue;
      }
      const DirectionPrimitive& b = design.directions[ids[1]];
      const Vec2 db = *projectDirection(geometry, t, b.direction);
      const std::string src = name(ids[0]) + "+" + name(ids[1]);
      if (!(std::abs(da.x() * db.y() - da.y() * db.x()) > kMinFrameSine))
        return bad("conflicting constraints on face " + std::to_string(t) + ": " + name(ids[0]) + " and " +
                   name(ids[1]) + " are parallel");
      if (a.length && b.length) {
        LogTarget lt;
        const auto L = frameLogTarget(da, *a.length, db, *b.length, cosPair, &lt.F);
        if (!L) return bad(src + ": no frame on face " + std::to_string(t));
        if (auto e = addFull(t, *L, src); !e.empty()) return bad(e);
        lt.face = t;
        lt.logG = *L;
        lt.cosAngle = cosPair;
        lt.source = src;
        mc.doubles.push_back(lt);
      } else {
        mc.angles.push_back({t, da, db, cosPair, src});
        if (a.length) mc.lengths.push_back({t, da, *a.length, name(ids[0])});
        if (b.length) mc.lengths.push_back({t, db, *b.length, name(ids[1])});
      }
    }
    for (size_t i = 0; i < design.angles.size(); ++i) {
      const AnglePrimitive& ap = design.angles[i];
      const std::string src = "angles[" + std::to_string(i) + "]";
      if (auto e = checkFace(ap.face, src); !e.empty()) return bad(e);
      const auto d1 = projectDirection(geometry, ap.face, ap.d1);
      const auto d2 = projectDirection(geometry, ap.face, ap.d2);
      if (!d1 || !d2) return bad(src + ": a direction is zero or normal to face " + std::to_string(ap.face));
      if (!(std::abs(d1->x() * d2->y() - d1->y() * d2->x()) > kMinFrameSine))
        return bad(src + ": d1 and d2 are parallel on face " + std::to_string(ap.face));
      mc.angles.push_back({ap.face, *d1, *d2, cosPair, src});
    }

    // ---- cut edges ----
    mc.cut.assign(nE, false);
    if (options.cut_features)
      for (int e = 0; e < nE; ++e)
        if (geometry.feature[e]) mc.cut[e] = true;

    // The neighbour of t (not across `curveEdge`) that n points into: the one whose unfolded centroid
    // offset makes the smallest angle with n, at most 60° (kCurveNeighbourMinCos), never across a cut edge.
    auto pickNeighbourAlong = [&](int t, int curveEdge, const Vec2& n, CurveConstraint& cc) {
      double best = kCurveNeighbourMinCos;
      for (auto h : mesh.fh_range(mesh.face_handle(t))) {
        const int e = mesh.edge_handle(h).idx();
        if (e == curveEdge || mesh.is_boundary(mesh.edge_handle(e)) || mc.cut[e]) continue;
        const Vec2 off = unfoldedCentroidOffset(mesh, geometry, t, e);
        const double along = off.dot(n);
        const double cosA = along / off.norm();
        if (along > 0 && cosA >= best) {
          best = cosA;
          cc.faceN = mesh.opposite_face_handle(h).idx();
          cc.edgeN = e;
          cc.hN = along;
        }
      }
    };

    // ---- feature / boundary curves (A_c with r = κ) and Eq. 4 sizing ----
    const double eps = A.epsilon_rel * diag;
    if ((A.feature_sizing) && !(eps > 0)) return bad("autos.epsilon_rel: must be positive");
    const bool anyCurveAuto = A.features || A.boundary;
    for (size_t ci = 0; ci < geometry.curves.size(); ++ci) {
      const FeatureCurve& fc = geometry.curves[ci];
      const bool wantAlign = fc.boundary ? A.boundary : A.features;
      const bool wantSize = A.feature_sizing && (anyCurveAuto ? wantAlign : true);
      if (!wantAlign && !wantSize) continue;
      const std::string src = std::string(fc.boundary ? "boundary" : "feature") + " curve " + std::to_string(ci);
      const std::vector<double> chordKappa =
          wantSize && options.sizing_curvature == SizingCurvature::Chord ? chordCurvature(mesh, fc, eps, sMin, sMax)
                                                                         : std::vector<double>();
      for (size_t pos = 0; pos < fc.halfedges.size(); ++pos) {
        const int hi = fc.halfedges[pos];
        const auto h = mesh.halfedge_handle(hi);
        const int e = mesh.edge_handle(h).idx();
        for (auto side : {h, mesh.opposite_halfedge_handle(h)}) {
          if (mesh.is_boundary(side)) continue;
          const int t = mesh.face_handle(side).idx();
          const Vec3 dir3 = point(mesh, mesh.to_vertex_handle(side)) - point(mesh, mesh.from_vertex_handle(side));
          const auto d = projectDirection(geometry, t, dir3);
          if (!d) continue;
          double kappa = geometry.curveKappa[side.idx()];
          if (!std::isfinite(kappa)) kappa = 0;
          if (wantAlign) {
            CurveConstraint cc;
            cc.face = t;
            cc.d = *d;
            cc.n = rot90(*d);  // face(side) lies to the left of its halfedge
            cc.r = kappa;
            cc.source = src;
            pickNeighbourAlong(t, e, cc.n, cc);
            const auto other = mesh.opposite_halfedge_handle(side);
            if (!mesh.is_boundary(other)) {
              cc.faceAcross = mesh.face_handle(other).idx();
              cc.edgeAcross = e;
            }
            mc.curves.push_back(cc);
          }
          if (wantSize) {
            const double ak = chordKappa.empty() ? std::abs(kappa) : chordKappa[pos];
            double l = sMax;
            if (ak > 0) {
              const double inner = eps * (2 / ak - eps);
              l = inner > 0 ? 2 * std::sqrt(inner) : sMin;  // Eq. 4
            }
            l = std::clamp(l, sMin, sMax);
            mc.lengths.push_back({t, *d, l, src + " sizing (Eq. 4)"});
          }
        }
      }
    }

    // ---- corner sectors of those curves (kCornerSectorMaxDeg): g-orthogonal edge directions ----
    std::vector<char> cornerFace(nF, 0);
    if (anyCurveAuto && A.curvature && N == 4) {
      auto onCurve = [&](Mesh::HalfedgeHandle h) {
        const auto eh = mesh.edge_handle(h);
        return mesh.is_boundary(eh) || geometry.feature[eh.idx()];
      };
      auto aligned = [&](Mesh::HalfedgeHandle h) { return mesh.is_boundary(mesh.edge_handle(h)) ? A.boundary : A.features; };
      for (auto v : mesh.vertices()) {
        if (!geometry.corner[v.idx()]) continue;  // three or more curve edges make a corner (feature_curves.h)
        int curveEdges = 0;
        for (auto h : mesh.voh_range(v)) curveEdges += onCurve(h);
        if (curveEdges < kCornerSectorMinCurves) continue;
        for (Mesh::HalfedgeHandle first : mesh.voh_range(v)) {
          if (mesh.is_boundary(first) || !onCurve(first)) continue;
          // Counter-clockwise from `first` (v → a, face(first) on its left) to the next curve edge.
          std::vector<Mesh::HalfedgeHandle> fan;
          double alpha = 0;
          Mesh::HalfedgeHandle h = first, last;
          while (true) {
            fan.push_back(h);
            alpha += geometry.cornerAngle[h.idx()];
            last = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));  // v → b, the face's other edge at v
            if (onCurve(last)) break;
            h = last;
          }
          if (!aligned(first) || !aligned(last)) continue;
          const double deg = alpha * 180 / kPi;
          if (!(deg >= kCornerSectorMinDeg && deg < kCornerSectorMaxDeg)) continue;
          bool userFace = false;
          for (auto fh : fan) userFace = userFace || full.count(mesh.face_handle(fh).idx());
          if (userFace) continue;  // a user frame or scale there decides g
          const std::string src = "corner sector at vertex " + std::to_string(v.idx()) + " (" + num(deg) + "°)";
          double phi = 0;  // angle of this face's first edge from `first`, unfolded around v
          for (auto fh : fan) {
            const int t = mesh.face_handle(fh).idx();
            const Vec2 u = halfedgeInFace(mesh, geometry, fh, t).normalized();
            AngleConstraint a{t, rotation(-phi) * u, rotation(alpha - phi) * u, 0.0, src};
            a.corner = true;
            mc.angles.push_back(a);
            cornerFace[t] = 1;
            phi += geometry.cornerAngle[fh.idx()];
          }
        }
      }
    }

    // ---- user curves ----
    for (size_t ci = 0; ci < design.curves.size(); ++ci) {
      const CurvePrimitive& cp = design.curves[ci];
      const std::string src = "curves[" + std::to_string(ci) + "]";
      const size_t np = cp.points.size();
      if (np < 2) return bad(src + ".points: a curve needs at least two points");
      if (cp.length && (!(*cp.length > 0) || !std::isfinite(*cp.length)))
        return bad(src + ".length: must be positive");
      if (cp.rate && !std::isfinite(*cp.rate)) return bad(src + ".rate: must be finite");
      std::vector<Vec3> X(np);
      for (size_t i = 0; i < np; ++i) {
        const SurfacePoint& sp = cp.points[i];
        const std::string ps = src + ".points[" + std::to_string(i) + "]";
        if (auto e = checkFace(sp.face, ps); !e.empty()) return bad(e);
        double sum = 0;
        X[i].setZero();
        int k = 0;
        for (auto v : mesh.fv_range(mesh.face_handle(sp.face))) {
          if (!std::isfinite(sp.bary[k])) return bad(ps + ".bary: not finite");
          X[i] += sp.bary[k] * point(mesh, v);
          sum += sp.bary[k];
          ++k;
        }
        if (!(std::abs(sum) > 1e-12)) return bad(ps + ".bary: weights sum to zero");
        X[i] /= sum;
      }
      for (size_t i = 0; i < np; ++i) {
        const int t = cp.points[i].face;
        if (i > 0 && cp.points[i - 1].face == t && i + 1 < np && cp.points[i + 1].face == t) continue;  // one per face run
        const Vec3 tan3 = X[std::min(i + 1, np - 1)] - X[i > 0 ? i - 1 : 0];
        const auto d = projectDirection(geometry, t, tan3);
        if (!d) continue;  // coincident points or tangent normal to the face: no direction here
        double kappa = 0;
        if (i > 0 && i + 1 < np) {
          const Vec2 s1 = toFace(geometry, t, X[i] - X[i - 1]), s2 = toFace(geometry, t, X[i + 1] - X[i]);
          const double len = 0.5 * (s1.norm() + s2.norm());
          if (s1.norm() > 0 && s2.norm() > 0 && len > 0)
            kappa = std::atan2(s1.x() * s2.y() - s1.y() * s2.x(), s1.dot(s2)) / len;
        }
        CurveConstraint cc;
        cc.face = t;
        cc.d = *d;
        cc.n = rot90(*d);
        cc.r = cp.rate.value_or(kappa);
        cc.source = src;
        // Right-hand neighbour: across the curve.
        double best = 0;
        for (auto h : mesh.fh_range(mesh.face_handle(t))) {
          const int e = mesh.edge_handle(h).idx();
          if (mesh.is_boundary(mesh.edge_handle(e))) continue;
          const Vec2 off = unfoldedCentroidOffset(mesh, geometry, t, e);
          const double c = -off.dot(cc.n) / off.norm();
          if (c > best) {
            best = c;
            cc.faceAcross = mesh.opposite_face_handle(h).idx();
            cc.edgeAcross = e;
          }
        }
        if (cp.cut_smoothness && cc.edgeAcross >= 0) mc.cut[cc.edgeAcross] = true;
        else {
          cc.faceAcross = -1;  // not cut: the smoothness energy already couples the two sides
          cc.edgeAcross = -1;
        }
        pickNeighbourAlong(t, cc.edgeAcross, cc.n, cc);
        mc.curves.push_back(cc);
        if (cp.length) mc.lengths.push_back({t, *d, *cp.length, src + ".length"});
      }
    }

    // ---- automatic principal-curvature double constraints ----
    if (A.curvature) {
      if (!(A.curvature_ratio_max >= 1)) return bad("autos.curvature_ratio_max: must be >= 1");
      if (!(A.curvature_ratio_min >= 1) || !std::isfinite(A.curvature_ratio_min))
        return bad("autos.curvature_ratio_min: must be a finite number >= 1");
      const double lnRatioMin = std::log(A.curvature_ratio_min);
      if (static_cast<int>(geometry.curvature.size()) != nF) return bad("autos.curvature: geometry has no curvature");
      for (int t = 0; t < nF; ++t) {
        if (full.count(t)) continue;  // user request wins
        if (cornerFace[t]) continue;  // the corner sector's angle: a frame would fix g there, the angle too
        const PrincipalCurvature& pc = geometry.curvature[t];
        if (!std::isfinite(pc.kmin) || !std::isfinite(pc.kmax) || !pc.dmin.allFinite()) continue;
        auto lengthOf = [&](double k) { return std::clamp(std::abs(k) > 0 ? 1 / std::abs(k) : sMax, sMin, sMax); };
        double lmin = lengthOf(pc.kmin), lmax = lengthOf(pc.kmax);  // along dmin / dmax
        const double big = std::max(lmin, lmax), small = std::min(lmin, lmax);
        if (big > A.curvature_ratio_max * small) (lmin > lmax ? lmin : lmax) = A.curvature_ratio_max * small;
        if (lnRatioMin > 0) {
          // Soft threshold of the anisotropy ρ = ln(l_big / l_small) at the same area (l_min·l_max kept),
          // rescaled so that the cap ρ_max = ln curvature_ratio_max stays where it is (see the header).
          const double rho = std::abs(std::log(lmax / lmin)), lnRatioMax = std::log(A.curvature_ratio_max);
          const double shrunk = lnRatioMax > lnRatioMin
                                    ? lnRatioMax * std::max(0.0, rho - lnRatioMin) / (lnRatioMax - lnRatioMin)
                                    : 0.0;
          const double lGeo = std::sqrt(lmin * lmax), half = 0.5 * (lmax >= lmin ? shrunk : -shrunk);
          lmax = lGeo * std::exp(half);
          lmin = lGeo * std::exp(-half);
        }
        const Vec2 d1 = pc.dmin.normalized(), d2 = rot90(d1);  // orthonormal by construction
        LogTarget lt;
        const auto L = frameLogTarget(d1, lmin, d2, lmax, 0, &lt.F);
        if (!L) continue;
        lt.face = t;
        lt.logG = *L;
        lt.cosAngle = 0;
        lt.source = "autos.curvature";
        mc.doubles.push_back(lt);
      }
    }
    res.status = Status::success();
  } catch (const std::exception& e) {
    res.status = Status::internal(std::string("metric constraints: ") + e.what());
  }
  return res;
}

}  // namespace mf
