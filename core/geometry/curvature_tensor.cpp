// computeCurvatureTensor: Cohen-Steiner & Morvan 2003 normal-cycle estimator, see curvature_tensor.h.
#include "core/geometry/curvature_tensor.h"
#include "core/common/threads.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <stdexcept>
#include <numeric>
#include <string>
#include <vector>
#if MF_HAS_THREADS
#include <thread>
#endif

namespace mf {

namespace {

using Sym3 = std::array<double, 6>;  // symmetric 3×3: (00, 01, 02, 11, 12, 22)

// The ball walk on the local (spatially ordered) copy of the mesh: the faces within `rings` vertex
// rings of face i, then every face sharing a vertex with a face already taken whose centroid lies
// within √radius2 of i's (curvature_tensor.h). Stamps instead of clearing: each walk gets two
// fresh vertex stamps (ring vertices; vertices whose faces were tried) and one face stamp.
class BallWalker {
 public:
  BallWalker(const std::vector<Vec3>& centroid, const std::vector<std::array<int, 3>>& faceVertices,
             const std::vector<int>& vfStart, const std::vector<int>& vfFaces)
      : centroid_(centroid), faceVertices_(faceVertices), vfStart_(vfStart), vfFaces_(vfFaces),
        faceStamp_(centroid.size(), -1), vertexStamp_(vfStart.size() - 1, -1) {}

  // The faces of i's ball into `faces` (cleared first), i first.
  void walk(int i, int rings, double radius2, std::vector<int>& faces) {
    const int stamp = walks_++;
    const int ringStamp = 2 * stamp, ballStamp = 2 * stamp + 1;
    ring_.clear();
    faces.clear();
    for (int v : faceVertices_[i]) {
      vertexStamp_[v] = ringStamp;
      ring_.push_back(v);
    }
    for (int k = 0; k < rings; ++k) {
      nextRing_.clear();
      for (int vi : ring_) {
        for (int j = vfStart_[vi]; j < vfStart_[vi + 1]; ++j) {
          const int g = vfFaces_[j];
          if (faceStamp_[g] == stamp) continue;
          faceStamp_[g] = stamp;
          faces.push_back(g);
          if (k + 1 < rings)
            for (int w : faceVertices_[g])
              if (vertexStamp_[w] != ringStamp) {
                vertexStamp_[w] = ringStamp;
                nextRing_.push_back(w);
              }
        }
      }
      ring_.swap(nextRing_);
    }
    // The geodesic ball: from every face of B so far, faces sharing a vertex whose centroid is
    // within `radius` of i's (B stays connected, so it does not jump across a thin gap).
    if (radius2 > 0) {
      const Vec3 c = centroid_[i];
      for (std::size_t q = 0; q < faces.size(); ++q) {
        for (int w : faceVertices_[faces[q]]) {
          if (vertexStamp_[w] == ballStamp) continue;
          vertexStamp_[w] = ballStamp;
          for (int j = vfStart_[w]; j < vfStart_[w + 1]; ++j) {
            const int g = vfFaces_[j];
            if (faceStamp_[g] == stamp) continue;
            if ((centroid_[g] - c).squaredNorm() > radius2) continue;
            faceStamp_[g] = stamp;
            faces.push_back(g);
          }
        }
      }
    }
  }

 private:
  const std::vector<Vec3>& centroid_;
  const std::vector<std::array<int, 3>>& faceVertices_;
  const std::vector<int>& vfStart_;
  const std::vector<int>& vfFaces_;
  std::vector<int> faceStamp_, vertexStamp_, ring_, nextRing_;
  int walks_ = 0;
};

// Wendland-type weight of the interpolation, (1 − q²)² for q = distance / support < 1: smooth,
// with zero slope where it ends, so a seed fades in and out of a face's estimate.
double seedWeight(double q2) { return q2 < 1 ? (1 - q2) * (1 - q2) : 0.0; }

// The seeded interpolation (curvature_tensor.h): seeds a quarter radius apart, each reaching the
// faces within 1.5 seed spacings, used when the spacing is at least one mean edge (igea at the
// design's radius: 6.5 edges per radius; skull, 3.5, and every smaller shared mesh keep every
// face's own ball). Measured on igea against every face's own ball (bench_curvature), |Δk| over
// the 95th percentile of |k|: p50 0.013, p90 0.052 (support 2: 0.018, 0.070; spacing 1/3: 0.026,
// 0.10), where the same ball at a 5 % larger radius differs by p50 0.016, p90 0.064.
constexpr double kSeedSpacingPerRadius = 0.25;
constexpr double kMinSeedSpacingEdges = 1.0;
constexpr double kSupportPerSeedSpacing = 1.5;

}  // namespace

CurvatureTensorResult computeCurvatureTensor(const Mesh& mesh, const Geometry& geometry,
                                             const CurvatureTensorOptions& options) {
  using Mat3 = Eigen::Matrix3d;
  CurvatureTensorResult r;
  try {
    const std::size_t nF = mesh.n_faces(), nE = mesh.n_edges(), nV = mesh.n_vertices();
    if (geometry.normal.size() != nF || geometry.area.size() != nF || geometry.centroid.size() != nF ||
        geometry.dihedral.size() != nE ||
        geometry.boundary.size() != nE) {
      r.status = Status::internal("computeCurvatureTensor: geometry does not match the mesh");
      return r;
    }
    if (options.rings < 1) {
      r.status = Status::invalid("computeCurvatureTensor: rings must be >= 1");
      return r;
    }
    if (!(options.radius >= 0) || !std::isfinite(options.radius)) {
      r.status = Status::invalid("computeCurvatureTensor: radius must be finite and >= 0");
      return r;
    }
    const double radius2 = options.radius * options.radius;

    // Per face: M_f = ½ Σ_{interior e ⊂ f} β(e)|e| ē ēᵀ.
    std::vector<Mat3> M(nF, Mat3::Zero());
    double edgeLengthSum = 0;
    for (auto f : mesh.faces()) {
      const int t = f.idx();
      for (auto h : mesh.fh_range(f)) {
        const int e = mesh.edge_handle(h).idx();
        const auto& pa = mesh.point(mesh.from_vertex_handle(h));
        const auto& pb = mesh.point(mesh.to_vertex_handle(h));
        const Vec3 d(pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]);
        const double l = d.norm();
        edgeLengthSum += l;
        if (geometry.boundary[e]) continue;
        if (!(l > 0)) continue;
        // β|e| ē ēᵀ = (β/|e|) d dᵀ
        M[t] += (0.5 * geometry.dihedral[e] / l) * (d * d.transpose());
      }
    }
    const double meanEdgeLength = nF ? edgeLengthSum / (3.0 * static_cast<double>(nF)) : 0;

    r.curvature.assign(nF, PrincipalCurvature{});
    // The walks below visit every face of every ball (~175 faces per face on skull, ~370 on igea
    // at the design's default radius) through accesses all over the face arrays. They run on a
    // local copy numbered along a Z-order (Morton) curve of the centroids, vertices in order of
    // first use, when that order is more local than the file's: neighbouring faces and
    // consecutive balls then share cache lines (skull, whose file order is scattered: 1.5–2.2 →
    // 0.7–0.8 s CPU; igea's triangle strips are already local and keep their order). The sets B
    // are those of the definition; only the order of the sums changes (rounding, ~1e-16 relative).
    std::vector<int> order(nF);  // local face index → mesh face index
    {
      Vec3 lo = geometry.centroid.empty() ? Vec3::Zero() : geometry.centroid[0], hi = lo;
      for (const Vec3& c : geometry.centroid) {
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
      }
      const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(1e-300));
      auto spread = [](std::uint64_t x) {  // the 21 low bits of x to every third bit
        x &= 0x1fffff;
        x = (x | x << 32) & 0x1f00000000ffffULL;
        x = (x | x << 16) & 0x1f0000ff0000ffULL;
        x = (x | x << 8) & 0x100f00f00f00f00fULL;
        x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
        x = (x | x << 2) & 0x1249249249249249ULL;
        return x;
      };
      std::vector<std::uint64_t> key(nF);
      for (std::size_t t = 0; t < nF; ++t) {
        const Vec3 q = ((geometry.centroid[t] - lo).cwiseQuotient(extent) * 2097151.0).cwiseMax(0.0).cwiseMin(2097151.0);
        key[t] = spread(static_cast<std::uint64_t>(q.x())) | spread(static_cast<std::uint64_t>(q.y())) << 1 |
                 spread(static_cast<std::uint64_t>(q.z())) << 2;
      }
      std::vector<int> morton(nF);
      std::iota(morton.begin(), morton.end(), 0);
      std::sort(morton.begin(), morton.end(), [&](int a, int b) { return key[a] != key[b] ? key[a] < key[b] : a < b; });
      // Keep the file's order when it is already as local (igea's triangle strips: there the
      // Z-order's jumps cost 10 %): the summed distance between consecutive centroids decides.
      auto stride = [&](const std::vector<int>& o) {
        double sum = 0;
        for (std::size_t k = 1; k < o.size(); ++k) sum += (geometry.centroid[o[k]] - geometry.centroid[o[k - 1]]).norm();
        return sum;
      };
      std::iota(order.begin(), order.end(), 0);
      if (stride(morton) < stride(order)) order.swap(morton);
    }
    // Local arrays: centroids, and per face the 6 entries of the symmetric M_f with |f| (7 numbers).
    std::vector<Vec3> centroid(nF);
    std::vector<std::array<double, 7>> measure(nF);
    std::vector<std::array<int, 3>> faceVertices(nF);
    std::vector<int> localVertex(nV, -1);
    int nLocalV = 0;
    for (std::size_t i = 0; i < nF; ++i) {
      const int t = order[i];
      centroid[i] = geometry.centroid[t];
      const Mat3& m = M[t];
      measure[i] = {m(0, 0), m(0, 1), m(0, 2), m(1, 1), m(1, 2), m(2, 2), geometry.area[t]};
      int k = 0;
      for (auto v : mesh.fv_range(mesh.face_handle(t))) {
        if (localVertex[v.idx()] < 0) localVertex[v.idx()] = nLocalV++;
        if (k < 3) faceVertices[i][k] = localVertex[v.idx()];
        ++k;
      }
    }
    // Vertices' faces as CSR over the local numbering.
    std::vector<int> vfStart(nLocalV + 1, 0), vfFaces;
    for (const auto& fv : faceVertices)
      for (int v : fv) ++vfStart[v + 1];
    for (int v = 0; v < nLocalV; ++v) vfStart[v + 1] += vfStart[v];
    vfFaces.resize(vfStart[nLocalV]);
    {
      std::vector<int> fill(vfStart.begin(), vfStart.end() - 1);
      for (std::size_t i = 0; i < nF; ++i)
        for (int v : faceVertices[i]) vfFaces[fill[v]++] = static_cast<int>(i);
    }
    BallWalker walker(centroid, faceVertices, vfStart, vfFaces);
    std::vector<int> faces;

    // T(B)·|B| and |B| of local face i's ball, from its definition.
    auto ballTensorWith = [&](BallWalker& w, std::vector<int>& ball, int i, Sym3& T) {
      w.walk(i, options.rings, radius2, ball);
      std::array<double, 7> sum{};
      for (int g : ball)
        for (int k = 0; k < 7; ++k) sum[k] += measure[g][k];
      const double areaB = sum[6];
      for (int k = 0; k < 6; ++k) T[k] = areaB > 0 ? sum[k] / areaB : 0.0;
      return areaB > 0;
    };
    auto ballTensor = [&](int i, Sym3& T) { return ballTensorWith(walker, faces, i, T); };
    // Local face i's principal curvatures from the 3D tensor T: projected onto its plane, in B̄_t.
    auto principal = [&](int i, const Sym3& t6) {
      const int t = order[i];
      Mat3 T;
      T << t6[0], t6[1], t6[2], t6[1], t6[3], t6[4], t6[2], t6[4], t6[5];
      const Vec3& e1 = geometry.e1[t];
      const Vec3& e2 = geometry.e2[t];
      Mat2 S;
      S(0, 0) = e1.dot(T * e1);
      S(1, 1) = e2.dot(T * e2);
      S(0, 1) = S(1, 0) = 0.5 * (e1.dot(T * e2) + e2.dot(T * e1));
      Eigen::SelfAdjointEigenSolver<Mat2> es(S);
      const Vec2 lambda = es.eigenvalues();  // ascending
      const Vec2 v0 = es.eigenvectors().col(0), v1 = es.eigenvectors().col(1);
      // Eigenvector of eigenvalue λ = direction of the other principal curvature (value λ).
      PrincipalCurvature pc;
      pc.kmin = lambda(0);
      pc.kmax = lambda(1);
      pc.dmin = v1.normalized();
      pc.dmax = v0.normalized();
      return pc;
    };

    // Seeds and interpolation (curvature_tensor.h): when the ball is many edges wide, the ball
    // estimate is evaluated at seed faces about `spacing` apart and interpolated in between.
    const double spacing = kSeedSpacingPerRadius * options.radius;
    const bool interpolate = options.interpolate && radius2 > 0 && spacing >= kMinSeedSpacingEdges * meanEdgeLength;
    if (!interpolate) {
      Sym3 T;
      for (std::size_t i = 0; i < nF; ++i)
        if (ballTensor(static_cast<int>(i), T)) r.curvature[order[i]] = principal(static_cast<int>(i), T);
      return r;
    }
    // Seeds: in the local (spatial) order, a face no earlier seed's ball of radius `spacing`
    // reached becomes a seed. So every face lies in the `spacing` ball of some seed, and the
    // seeds are at least `spacing` apart.
    const double spacing2 = spacing * spacing;
    std::vector<char> covered(nF, 0);
    std::vector<int> seeds;
    for (std::size_t ii = 0; ii < nF; ++ii) {
      if (covered[ii]) continue;
      const int i = static_cast<int>(ii);
      seeds.push_back(i);
      walker.walk(i, options.rings, spacing2, faces);
      for (int g : faces) covered[g] = 1;
    }
    // Interpolation by weighted linear least squares (moving least squares): each face fits
    // T(u) ≈ T₀ + u₁ T₁ + u₂ T₂ to the seeds' tensors, u the seed's centroid offset in the face's
    // plane (B̄_t), weights seedWeight(|offset|²/support²) over the seeds whose ball of radius
    // `support` (geodesic, as B) reaches the face, and takes T₀. Linear precision: a tensor that
    // varies linearly is reproduced, so the error is second order in the seed distance, where a
    // weighted average (partition of unity) would have a first-order one wherever the seeds
    // around a face are lopsided. The fit falls back to that weighted average when the seeds do
    // not span the plane (their weighted covariance has an eigenvalue below (spacing/4)²), and to
    // the face's own ball when no seed reaches it (a ring face farther than `support`).
    const double support = kSupportPerSeedSpacing * spacing, support2 = support * support;
    // Per face: Σw, Σw u₁, Σw u₂, Σw u₁², Σw u₁u₂, Σw u₂², then Σw T, Σw u₁ T, Σw u₂ T (6 each).
    constexpr int kAcc = 24;
    std::vector<double> acc(nF * kAcc, 0.0);
    // The seeds' ball tensors first (independent; natively the second half of the seeds on a second
    // thread with its own walker), then their weights spread in seed order as before.
    const std::size_t nSeeds = seeds.size();
    std::vector<Sym3> seedTensor(nSeeds);
    std::vector<char> seedHasBall(nSeeds, 0);
    auto seedTensors = [&](BallWalker& w, std::vector<int>& ball, std::size_t k0, std::size_t k1) {
      for (std::size_t k = k0; k < k1; ++k) seedHasBall[k] = ballTensorWith(w, ball, seeds[k], seedTensor[k]);
    };
#if MF_HAS_THREADS
    if (nSeeds >= 2) {
      std::string secondError;
      std::thread second([&] {
        try {
          BallWalker w(centroid, faceVertices, vfStart, vfFaces);
          std::vector<int> ball;
          seedTensors(w, ball, nSeeds / 2, nSeeds);
        } catch (const std::exception& e) {
          secondError = std::string("seed thread: ") + e.what();
        }
      });
      try {
        seedTensors(walker, faces, 0, nSeeds / 2);
      } catch (...) {
        second.join();
        throw;
      }
      second.join();
      if (!secondError.empty()) throw std::runtime_error(secondError);
    } else
#endif
      seedTensors(walker, faces, 0, nSeeds);
    Sym3 T;
    for (std::size_t k = 0; k < nSeeds; ++k) {
      if (!seedHasBall[k]) continue;
      const int s = seeds[k];
      T = seedTensor[k];
      walker.walk(s, options.rings, support2, faces);
      const Vec3 cs = centroid[s];
      for (int g : faces) {
        const Vec3 d = cs - centroid[g];
        const double w = seedWeight(d.squaredNorm() / support2);
        if (!(w > 0)) continue;
        const int t = order[g];
        const double u1 = d.dot(geometry.e1[t]), u2 = d.dot(geometry.e2[t]);
        double* a = &acc[static_cast<std::size_t>(g) * kAcc];
        a[0] += w;
        a[1] += w * u1;
        a[2] += w * u2;
        a[3] += w * u1 * u1;
        a[4] += w * u1 * u2;
        a[5] += w * u2 * u2;
        for (int k = 0; k < 6; ++k) {
          a[6 + k] += w * T[k];
          a[12 + k] += w * u1 * T[k];
          a[18 + k] += w * u2 * T[k];
        }
      }
    }
    const double minVariance = 0.0625 * spacing2;  // (spacing/4)²
    for (std::size_t ii = 0; ii < nF; ++ii) {
      const int i = static_cast<int>(ii);
      const double* a = &acc[ii * kAcc];
      if (!(a[0] > 0)) {
        if (ballTensor(i, T)) r.curvature[order[i]] = principal(i, T);
        continue;
      }
      // Weighted means ū, T̄ and covariances C = cov(u, u), cov(u, T); T₀ = T̄ − ūᵀ C⁻¹ cov(u, T).
      const double W = a[0], m1 = a[1] / W, m2 = a[2] / W;
      const double c11 = a[3] / W - m1 * m1, c12 = a[4] / W - m1 * m2, c22 = a[5] / W - m2 * m2;
      const double half = 0.5 * (c11 + c22), dev = std::sqrt(0.25 * (c11 - c22) * (c11 - c22) + c12 * c12);
      const bool linear = half - dev >= minVariance;
      double g1 = 0, g2 = 0;  // ūᵀ C⁻¹
      if (linear) {
        const double det = c11 * c22 - c12 * c12;
        g1 = (m1 * c22 - m2 * c12) / det;
        g2 = (m2 * c11 - m1 * c12) / det;
      }
      for (int k = 0; k < 6; ++k) {
        const double mean = a[6 + k] / W;
        const double cov1 = a[12 + k] / W - m1 * mean, cov2 = a[18 + k] / W - m2 * mean;
        T[k] = mean - (g1 * cov1 + g2 * cov2);
      }
      r.curvature[order[i]] = principal(i, T);
    }
  } catch (const std::exception& e) {
    r.status = Status::internal(std::string("computeCurvatureTensor: ") + e.what());
  }
  return r;
}

}  // namespace mf
