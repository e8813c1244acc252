// Meshes built in code for the metric tests: a flat grid, a flat disk of concentric rings, a folded
// sheet (two flat rectangles meeting at a 90° feature) and two triangular pages at a crease.
#pragma once
#include <cmath>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf::test {

// [0, w] x [0, h] in the z = 0 plane, nx x ny squares each split in two; the diagonal alternates so
// the faces' first edges (hence B̄_t) point in several directions.
inline Mesh makeGrid(int nx, int ny, double w = 1, double h = 1) {
  Mesh m;
  std::vector<Mesh::VertexHandle> v;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) v.push_back(m.add_vertex(Mesh::Point(w * i / nx, h * j / ny, 0)));
  auto id = [&](int i, int j) { return v[j * (nx + 1) + i]; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if ((i + j) % 2) {
        m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
        m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
      } else {
        m.add_face(id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
        m.add_face(id(i, j), id(i + 1, j), id(i, j + 1));
      }
    }
  return m;
}

// Unit disk: a centre vertex and rings r = k/K with 6k vertices each, joined by a merge of angles.
inline Mesh makeDisk(int K) {
  Mesh m;
  std::vector<std::vector<Mesh::VertexHandle>> ring(K + 1);
  ring[0].push_back(m.add_vertex(Mesh::Point(0, 0, 0)));
  for (int k = 1; k <= K; ++k)
    for (int i = 0; i < 6 * k; ++i) {
      const double a = 2 * kPi * i / (6 * k), r = double(k) / K;
      ring[k].push_back(m.add_vertex(Mesh::Point(r * std::cos(a), r * std::sin(a), 0)));
    }
  for (int i = 0; i < 6; ++i) m.add_face(ring[0][0], ring[1][i], ring[1][(i + 1) % 6]);
  for (int k = 2; k <= K; ++k) {
    const int ni = 6 * (k - 1), no = 6 * k;
    int a = 0, b = 0;  // walk inner (a) and outer (b) rings by angle
    while (a < ni || b < no) {
      const double ta = (a + 1.0) / ni, tb = (b + 1.0) / no;
      if (b < no && (a >= ni || tb <= ta)) {
        m.add_face(ring[k - 1][a % ni], ring[k][b], ring[k][(b + 1) % no]);
        ++b;
      } else {
        m.add_face(ring[k - 1][a % ni], ring[k][b % no], ring[k - 1][(a + 1) % ni]);
        ++a;
      }
    }
  }
  return m;
}

// Folded sheet: face A in z = 0 for x ∈ [−1, 0], face B in x = 0 for z ∈ [0, 1], y ∈ [0, 1] for both;
// the fold (a 90° feature) is the y axis. n cells per unit length.
inline Mesh makeFold(int n) {
  Mesh m;
  std::vector<Mesh::VertexHandle> v;
  // Parameter u ∈ [−1, 1]: u ≤ 0 → (u, y, 0), u > 0 → (0, y, u).
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= 2 * n; ++i) {
      const double u = -1 + double(i) / n, y = double(j) / n;
      v.push_back(m.add_vertex(u <= 0 ? Mesh::Point(u, y, 0) : Mesh::Point(0, y, u)));
    }
  auto id = [&](int i, int j) { return v[j * (2 * n + 1) + i]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < 2 * n; ++i) {
      // Orientation: normals +z on A; on B the same orientation gives −x (consistent across the fold).
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

// Two triangular pages hinged at a 90° crease: apex at the origin, the crease along +x to (1, 0, 0),
// each page's other side at `apexDeg` from it (one page in z = 0, the other in y = 0), n rows of the
// triangular grid each. Three curve edges meet at the apex (two boundary sides and the crease); each
// page's apex sector is the single face there.
inline Mesh makeBook(int n, double apexDeg) {
  Mesh m;
  const double a = apexDeg * kPi / 180;
  const Mesh::Point A(1, 0, 0), B(std::cos(a), std::sin(a), 0), C(std::cos(a), 0, std::sin(a));
  std::vector<std::vector<Mesh::VertexHandle>> p(n + 1), q(n + 1);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      p[i].push_back(m.add_vertex(A * (double(i) / n) + B * (double(j) / n)));
      q[i].push_back(j == 0 ? p[i][0] : m.add_vertex(A * (double(i) / n) + C * (double(j) / n)));
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      m.add_face(p[i][j], p[i + 1][j], p[i][j + 1]);
      if (i + j + 1 < n) m.add_face(p[i + 1][j], p[i + 1][j + 1], p[i][j + 1]);
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {  // the other orientation: the crease edges run the other way
      m.add_face(q[i][j], q[i][j + 1], q[i + 1][j]);
      if (i + j + 1 < n) m.add_face(q[i + 1][j], q[i][j + 1], q[i + 1][j + 1]);
    }
  return m;
}

}  // namespace mf::test
