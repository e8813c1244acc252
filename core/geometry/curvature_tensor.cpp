// computeCurvatureTensor: Cohen-Steiner & Morvan 2003 normal-cycle estimator, see curvature_tensor.h.
#include "core/geometry/curvature_tensor.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <numeric>
#include <string>
#include <vector>

namespace mf {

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
    for (auto f : mesh.faces()) {
      const int t = f.idx();
      for (auto h : mesh.fh_range(f)) {
        const int e = mesh.edge_handle(h).idx();
        if (geometry.boundary[e]) continue;
        const auto& pa = mesh.point(mesh.from_vertex_handle(h));
        const auto& pb = mesh.point(mesh.to_vertex_handle(h));
        const Vec3 d(pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]);
        const double l = d.norm();
        if (!(l > 0)) continue;
        // β|e| ē ēᵀ = (β/|e|) d dᵀ
        M[t] += (0.5 * geometry.dihedral[e] / l) * (d * d.transpose());
      }
    }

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
    std::vector<int> faceStamp(nF, -1), vertexStamp(nLocalV, -1);
    std::vector<int> ring, nextRing, faces;
    for (std::size_t ii = 0; ii < nF; ++ii) {
      const int i = static_cast<int>(ii);
      const int t = order[ii];
      // B: faces within `rings` vertex rings.
      ring.clear();
      faces.clear();
      for (int v : faceVertices[i]) {
        vertexStamp[v] = i;
        ring.push_back(v);
      }
      for (int k = 0; k < options.rings; ++k) {
        nextRing.clear();
        for (int vi : ring) {
          for (int j = vfStart[vi]; j < vfStart[vi + 1]; ++j) {
            const int g = vfFaces[j];
            if (faceStamp[g] == i) continue;
            faceStamp[g] = i;
            faces.push_back(g);
            if (k + 1 < options.rings)
              for (int w : faceVertices[g])
                if (vertexStamp[w] != i) {
                  vertexStamp[w] = i;
                  nextRing.push_back(w);
                }
          }
        }
        ring.swap(nextRing);
      }
      // The geodesic ball: from every face of B so far, faces sharing a vertex whose centroid is
      // within `radius` of t's (B stays connected, so it does not jump across a thin gap).
      if (radius2 > 0) {
        const Vec3 c = centroid[i];
        const int ballStamp = i + static_cast<int>(nF);  // vertices whose faces were tried for this ball
        for (std::size_t q = 0; q < faces.size(); ++q) {
          for (int w : faceVertices[faces[q]]) {
            if (vertexStamp[w] == ballStamp) continue;
            vertexStamp[w] = ballStamp;
            for (int j = vfStart[w]; j < vfStart[w + 1]; ++j) {
              const int g = vfFaces[j];
              if (faceStamp[g] == i) continue;
              if ((centroid[g] - c).squaredNorm() > radius2) continue;
              faceStamp[g] = i;
              faces.push_back(g);
            }
          }
        }
      }
      std::array<double, 7> sum{};
      for (int g : faces)
        for (int k = 0; k < 7; ++k) sum[k] += measure[g][k];
      Mat3 T;
      T << sum[0], sum[1], sum[2], sum[1], sum[3], sum[4], sum[2], sum[4], sum[5];
      const double areaB = sum[6];
      PrincipalCurvature pc;
      if (areaB > 0) {
        T /= areaB;
        // Projection onto the face plane, in B̄_t coordinates.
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
        pc.kmin = lambda(0);
        pc.kmax = lambda(1);
        pc.dmin = v1.normalized();
        pc.dmax = v0.normalized();
      }
      r.curvature[t] = pc;
    }
  } catch (const std::exception& e) {
    r.status = Status::internal(std::string("computeCurvatureTensor: ") + e.what());
  }
  return r;
}

}  // namespace mf
