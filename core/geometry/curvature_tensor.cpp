// computeCurvatureTensor: Cohen-Steiner & Morvan 2003 normal-cycle estimator, see curvature_tensor.h.
#include "core/geometry/curvature_tensor.h"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <exception>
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
    // Flat adjacency (faces' vertices, vertices' faces as CSR): the neighbourhood walks below visit
    // every face of every ball, so they avoid the circulators.
    std::vector<std::array<int, 3>> faceVertices(nF);
    std::vector<int> vfStart(nV + 1, 0), vfFaces;
    for (auto f : mesh.faces()) {
      int k = 0;
      for (auto v : mesh.fv_range(f)) {
        if (k < 3) faceVertices[f.idx()][k] = v.idx();
        ++k;
        ++vfStart[v.idx() + 1];
      }
    }
    for (std::size_t v = 0; v < nV; ++v) vfStart[v + 1] += vfStart[v];
    vfFaces.resize(vfStart[nV]);
    {
      std::vector<int> fill(vfStart.begin(), vfStart.end() - 1);
      for (std::size_t t = 0; t < nF; ++t)
        for (int v : faceVertices[t]) vfFaces[fill[v]++] = static_cast<int>(t);
    }
    std::vector<int> faceStamp(nF, -1), vertexStamp(nV, -1);
    std::vector<int> ring, nextRing, faces;
    for (std::size_t tt = 0; tt < nF; ++tt) {
      const int t = static_cast<int>(tt);
      // B: faces within `rings` vertex rings.
      ring.clear();
      faces.clear();
      for (int v : faceVertices[t]) {
        vertexStamp[v] = t;
        ring.push_back(v);
      }
      for (int k = 0; k < options.rings; ++k) {
        nextRing.clear();
        for (int vi : ring) {
          for (int j = vfStart[vi]; j < vfStart[vi + 1]; ++j) {
            const int g = vfFaces[j];
            if (faceStamp[g] == t) continue;
            faceStamp[g] = t;
            faces.push_back(g);
            if (k + 1 < options.rings)
              for (int w : faceVertices[g])
                if (vertexStamp[w] != t) {
                  vertexStamp[w] = t;
                  nextRing.push_back(w);
                }
          }
        }
        ring.swap(nextRing);
      }
      // The geodesic ball: from every face of B so far, faces sharing a vertex whose centroid is
      // within `radius` of t's (B stays connected, so it does not jump across a thin gap).
      if (radius2 > 0) {
        const Vec3 c = geometry.centroid[t];
        const int ballStamp = t + static_cast<int>(nF);  // vertices whose faces were tried for this ball
        for (std::size_t i = 0; i < faces.size(); ++i) {
          for (int w : faceVertices[faces[i]]) {
            if (vertexStamp[w] == ballStamp) continue;
            vertexStamp[w] = ballStamp;
            for (int j = vfStart[w]; j < vfStart[w + 1]; ++j) {
              const int g = vfFaces[j];
              if (faceStamp[g] == t) continue;
              if ((geometry.centroid[g] - c).squaredNorm() > radius2) continue;
              faceStamp[g] = t;
              faces.push_back(g);
            }
          }
        }
      }
      Mat3 T = Mat3::Zero();
      double areaB = 0;
      for (int g : faces) {
        T += M[g];
        areaB += geometry.area[g];
      }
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
