// Basic numeric types and per-element containers used across core/.
// Data is typed by where it lives so a signature says what it holds: FaceData<double> has one
// entry per face, indexed by the OpenMesh face index; EdgeData by edge index; VertexData by vertex index.
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace mf {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;

template <class T> using FaceData = std::vector<T>;
template <class T> using EdgeData = std::vector<T>;
template <class T> using VertexData = std::vector<T>;
template <class T> using HalfedgeData = std::vector<T>;

constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  double r = std::remainder(a, 2 * kPi);  // in [-pi, pi]; never loops, NaN stays NaN
  return r <= -kPi ? r + 2 * kPi : r;
}

}  // namespace mf
