#include "core/geometry/smooth_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace mf {

namespace {

// Taubin's pair: λ = 0.5, μ = −0.53 (pass band k_PB = 1/λ + 1/μ ≈ 0.11 of the uniform Laplacian's range).
constexpr double kTaubinLambda = 0.5;
constexpr double kTaubinMu = -0.53;

}  // namespace

std::vector<Vec3> taubinSmoothedPositions(const Mesh& mesh, int iterations) {
  const int V = static_cast<int>(mesh.n_vertices());
  std::vector<Vec3> x(V), next(V);
  for (int v = 0; v < V; ++v) x[v] = vertexPosition(mesh, mesh.vertex_handle(v));
  if (iterations <= 0 || V == 0) return x;
  // One-ring neighbours in one flat array (CSR); boundary vertices fixed.
  std::vector<int> start(V + 1, 0), ring;
  std::vector<char> fixed(V, 0);
  ring.reserve(2 * mesh.n_edges());
  for (int v = 0; v < V; ++v) {
    const auto vh = mesh.vertex_handle(v);
    fixed[v] = mesh.is_boundary(vh);
    for (auto w : mesh.vv_range(vh)) ring.push_back(w.idx());
    start[v + 1] = static_cast<int>(ring.size());
  }
  auto step = [&](double factor) {
    for (int v = 0; v < V; ++v) {
      const int n = start[v + 1] - start[v];
      if (fixed[v] || n == 0) {
        next[v] = x[v];
        continue;
      }
      Vec3 mean = Vec3::Zero();
      for (int k = start[v]; k < start[v + 1]; ++k) mean += x[ring[k]];
      next[v] = x[v] + factor * (mean / n - x[v]);
    }
    x.swap(next);
  };
  for (int i = 0; i < iterations; ++i) {
    step(kTaubinLambda);
    step(kTaubinMu);
  }
  return x;
}

Mesh taubinSmoothed(const Mesh& mesh, int iterations) {
  const std::vector<Vec3> x = taubinSmoothedPositions(mesh, iterations);
  Mesh out = mesh;
  for (std::size_t v = 0; v < x.size(); ++v)
    out.set_point(out.vertex_handle(static_cast<int>(v)), Mesh::Point(x[v].x(), x[v].y(), x[v].z()));
  return out;
}

FaceData<Mat2> faceMapToInput(const Geometry& from, const Geometry& to) {
  const std::size_t F = std::min(from.cornerUV.size(), to.cornerUV.size());
  FaceData<Mat2> A(F, Mat2::Identity());
  for (std::size_t t = 0; t < F; ++t) {
    Mat2 Cf, Ct;
    Cf.col(0) = from.cornerUV[t][1];
    Cf.col(1) = from.cornerUV[t][2];
    Ct.col(0) = to.cornerUV[t][1];
    Ct.col(1) = to.cornerUV[t][2];
    if (std::abs(Cf.determinant()) > 0) A[t] = Ct * Cf.inverse();
  }
  return A;
}

double totalAbsoluteCurvature(const Mesh& mesh) {
  std::vector<Vec3> x(mesh.n_vertices());
  for (auto v : mesh.vertices()) x[v.idx()] = vertexPosition(mesh, v);
  return totalAbsoluteCurvature(mesh, x);
}

double totalAbsoluteCurvature(const Mesh& mesh, const std::vector<Vec3>& positions) {
  std::vector<double> angleSum(mesh.n_vertices(), 0.0);
  for (auto f : mesh.faces()) {
    const std::array<int, 3> c = faceCorners(mesh, f);
    Vec3 p[3];
    for (int k = 0; k < 3; ++k) p[k] = positions[c[k]];
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      angleSum[c[k]] += std::atan2(a.cross(b).norm(), a.dot(b));
    }
  }
  double total = 0;
  for (auto v : mesh.vertices())
    if (!mesh.is_boundary(v)) total += std::abs(2 * kPi - angleSum[v.idx()]);
  return total;
}

}  // namespace mf
