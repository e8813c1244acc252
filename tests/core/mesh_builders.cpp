#include "mesh_builders.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>

namespace mf::test {

Mesh makeMesh(const std::vector<Vec3>& positions, const std::vector<std::array<int, 3>>& faces) {
  Mesh mesh;
  std::vector<Mesh::VertexHandle> vh;
  vh.reserve(positions.size());
  for (const Vec3& p : positions) vh.push_back(mesh.add_vertex(Mesh::Point(p.x(), p.y(), p.z())));
  for (const auto& f : faces) mesh.add_face(vh[f[0]], vh[f[1]], vh[f[2]]);
  return mesh;
}

Mesh icosphere(double R, int level) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& q : p) q.normalize();
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back((p[a] + p[b]).normalized());
      return mid[key] = static_cast<int>(p.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (auto& tri : f) {
      int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f.swap(g);
  }
  for (auto& q : p) q *= R;
  return makeMesh(p, f);
}

namespace {

// The open cylinder's vertices and faces (rows j = 0..nZ of nTheta vertices, vertex id j·nTheta + i).
void cylinderSides(double R, double height, int nTheta, int nZ, std::vector<Vec3>& p,
                   std::vector<std::array<int, 3>>& f) {
  for (int j = 0; j <= nZ; ++j)
    for (int i = 0; i < nTheta; ++i) {
      double a = 2 * kPi * i / nTheta;
      p.emplace_back(R * std::cos(a), R * std::sin(a), height * j / nZ);
    }
  auto id = [&](int i, int j) { return j * nTheta + (i % nTheta); };
  for (int j = 0; j < nZ; ++j)
    for (int i = 0; i < nTheta; ++i) {
      // Outward normal: counter-clockwise seen from outside (theta increasing, then z).
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

}  // namespace

Mesh cylinder(double R, double height, int nTheta, int nZ) {
  std::vector<Vec3> p;
  std::vector<std::array<int, 3>> f;
  cylinderSides(R, height, nTheta, nZ, p, f);
  return makeMesh(p, f);
}

Mesh cappedCylinder(double R, double height, int nTheta, int nZ) {
  std::vector<Vec3> p;
  std::vector<std::array<int, 3>> f;
  cylinderSides(R, height, nTheta, nZ, p, f);
  auto id = [&](int i, int j) { return j * nTheta + (i % nTheta); };
  const int bottom = static_cast<int>(p.size());
  p.emplace_back(0, 0, 0);
  const int top = static_cast<int>(p.size());
  p.emplace_back(0, 0, height);
  for (int i = 0; i < nTheta; ++i) {
    f.push_back({bottom, id(i + 1, 0), id(i, 0)});     // normal −z
    f.push_back({top, id(i, nZ), id(i + 1, nZ)});      // normal +z
  }
  return makeMesh(p, f);
}

Mesh planarGrid(double sx, double sy, int nx, int ny, double jitter) {
  std::vector<Vec3> p;
  std::vector<std::array<int, 3>> f;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      double x = sx * i / nx, y = sy * j / ny;
      if (jitter > 0 && i > 0 && j > 0 && i < nx && j < ny) {
        x += u(rng) * sx / nx;
        y += u(rng) * sy / ny;
      }
      p.emplace_back(x, y, 0);
    }
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if ((i + j) % 2 == 0) {
        f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        f.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        f.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return makeMesh(p, f);
}

Mesh flatDisk(double R, int rings, int nBoundary) {
  // Rings of vertices; consecutive rings are stitched by a merge walk on the angle.
  std::vector<Vec3> p = {Vec3::Zero()};
  std::vector<std::vector<int>> ring(rings + 1);
  ring[0] = {0};
  std::vector<std::vector<double>> angle(rings + 1);
  angle[0] = {0};
  for (int k = 1; k <= rings; ++k) {
    int n = std::max(3, static_cast<int>(std::lround(static_cast<double>(nBoundary) * k / rings)));
    double r = R * k / rings, offset = (k % 2) * kPi / n;
    for (int i = 0; i < n; ++i) {
      double a = offset + 2 * kPi * i / n;
      ring[k].push_back(static_cast<int>(p.size()));
      angle[k].push_back(a);
      p.emplace_back(r * std::cos(a), r * std::sin(a), 0);
    }
  }
  std::vector<std::array<int, 3>> f;
  for (int i = 0; i < static_cast<int>(ring[1].size()); ++i)
    f.push_back({0, ring[1][i], ring[1][(i + 1) % ring[1].size()]});
  for (int k = 1; k < rings; ++k) {
    const auto& in = ring[k];
    const auto& out = ring[k + 1];
    const int ni = static_cast<int>(in.size()), no = static_cast<int>(out.size());
    // Advance along whichever ring's next vertex has the smaller angle (unwrapped from the start).
    auto unwrapped = [&](const std::vector<double>& a, int i, double base) {
      double x = a[i % a.size()] + 2 * kPi * (i / static_cast<int>(a.size()));
      return x < base ? x + 2 * kPi : x;
    };
    double base = std::min(angle[k][0], angle[k + 1][0]) - 1e-9;
    int i = 0, o = 0;
    while (i < ni || o < no) {
      double ai = unwrapped(angle[k], i + 1, base), ao = unwrapped(angle[k + 1], o + 1, base);
      if (o < no && (i >= ni || ao <= ai)) {
        f.push_back({in[i % ni], out[o % no], out[(o + 1) % no]});
        ++o;
      } else {
        f.push_back({in[i % ni], out[o % no], in[(i + 1) % ni]});
        ++i;
      }
    }
  }
  return makeMesh(p, f);
}

}  // namespace mf::test
