// Helpers shared by the connection tests and bench/bench_connection.cpp: meshes built in code and
// metrics with known properties (random smooth, pulled back from a map, constant).
#pragma once
#include <cmath>
#include <functional>
#include <random>
#include <sstream>
#include <string>

#include "core/common/types.h"
#include "core/geometry/geometry.h"
#include "core/mesh/load_mesh.h"
#include "core/metric/metric.h"

namespace mf::test {

// The unit square grid (n×n cells, one diagonal each) with vertex (i, j) at displace(i, j, (i/n, j/n)):
// for slivers; planarGrid is the undisplaced case.
inline LoadMeshResult displacedPlanarGrid(int n, const std::function<Vec2(int, int, Vec2)>& displace) {
  std::ostringstream obj;
  obj.precision(17);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const Vec2 p = displace(i, j, Vec2(double(i) / n, double(j) / n));
      obj << "v " << p.x() << ' ' << p.y() << " 0\n";
    }
  auto id = [n](int i, int j) { return j * (n + 1) + i + 1; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      obj << "f " << id(i, j) << ' ' << id(i + 1, j) << ' ' << id(i + 1, j + 1) << '\n';
      obj << "f " << id(i, j) << ' ' << id(i + 1, j + 1) << ' ' << id(i, j + 1) << '\n';
    }
  const std::string s = obj.str();
  return loadMeshFromBuffer(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), "grid.obj");
}

// Planar grid of [x0, x0+size]² with n×n cells, each split along the same diagonal, through the
// project's own loader (so it is a validated Mesh). z = 0, faces counter-clockwise seen from +z.
inline LoadMeshResult planarGrid(int n, double x0 = 0, double size = 1) {
  return displacedPlanarGrid(n, [&](int, int, Vec2 p) { return Vec2(x0 + size * p.x(), x0 + size * p.y()); });
}

// The face frame B̄_t restricted to the xy plane (for planar meshes in z = 0): Q_t = [e1 e2] (2x2),
// mapping B̄_t coordinates to world xy coordinates.
inline Mat2 planarFrame(const Geometry& geo, int t) {
  Mat2 Q;
  Q << geo.e1[t].x(), geo.e2[t].x(), geo.e1[t].y(), geo.e2[t].y();
  return Q;
}

// g_t = Q_tᵀ gWorld(centroid) Q_t for a metric given in world xy coordinates on a planar mesh.
inline Metric planarMetric(const Geometry& geo, const std::function<Mat2(Vec2)>& gWorld) {
  Metric m;
  m.logG.resize(geo.area.size());
  for (std::size_t t = 0; t < geo.area.size(); ++t) {
    const Mat2 Q = planarFrame(geo, static_cast<int>(t));
    const Vec2 c(geo.centroid[t].x(), geo.centroid[t].y());
    m.logG[t] = logSym(Q.transpose() * gWorld(c) * Q);
  }
  return m;
}

// A random smooth metric on any surface: logG_t = B̄_tᵀ T(centroid) B̄_t with T a smooth symmetric 3x3
// tensor field, T(x) = Σ_j S_j sin(2π freq k_j·x / diag + φ_j), entries of S_j uniform in [−amp, amp].
inline Metric smoothRandomMetric(const Geometry& geo, unsigned seed, double amplitude, double freq = 1.5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  struct Wave { Eigen::Matrix3d S; Vec3 k; double phi; };
  std::vector<Wave> waves(3);
  const double diag = geo.bboxDiagonal > 0 ? geo.bboxDiagonal : 1;
  for (auto& w : waves) {
    Eigen::Matrix3d S;
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) S(i, j) = S(j, i) = amplitude * U(rng);
    w.S = S;
    w.k = Vec3(U(rng), U(rng), U(rng)).normalized() * (2 * kPi * freq / diag);
    w.phi = kPi * U(rng);
  }
  Metric m;
  m.logG.resize(geo.area.size());
  for (std::size_t t = 0; t < geo.area.size(); ++t) {
    Eigen::Matrix3d T = Eigen::Matrix3d::Zero();
    for (const auto& w : waves) T += w.S * std::sin(w.k.dot(geo.centroid[t]) + w.phi);
    Eigen::Matrix<double, 3, 2> B;
    B.col(0) = geo.e1[t];
    B.col(1) = geo.e2[t];
    Mat2 L = B.transpose() * T * B;
    L(0, 1) = L(1, 0) = 0.5 * (L(0, 1) + L(1, 0));
    m.logG[t] = L;
  }
  return m;
}

}  // namespace mf::test
