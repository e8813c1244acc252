// A scanned-looking sphere for the automatic-constraint tests (metric and pipeline suites): an
// icosahedron subdivided `level` times (20·4^level faces), projected onto the sphere of radius R,
// then every vertex moved along its radius by a uniform random amount in [−noise·h, noise·h],
// h the mean edge length. Deterministic on every platform (own generator, no std:: distributions,
// which differ between libstdc++ and the wasm build's libc++).
#pragma once
#include <cstdint>

#include "core/common/types.h"
#include "core/mesh/mesh.h"
#include "mesh_builders.h"

namespace mf::test {

inline Mesh noisySphere(double R, int level, double noise, std::uint64_t seed = 7) {
  Mesh mesh = icosphere(R, level);
  double sum = 0;  // mean edge length: each face's three edges (every edge is seen by two faces)
  for (auto f : mesh.faces())
    for (auto he : mesh.fh_range(f)) sum += mesh.calc_edge_length(he);
  const double h = sum / (3.0 * mesh.n_faces());
  std::uint64_t s = seed;
  auto uniform = [&s] {  // 64-bit LCG (Knuth's MMIX constants), top 53 bits → [0, 1)
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  for (auto v : mesh.vertices()) mesh.set_point(v, mesh.point(v) * ((R + noise * h * (2 * uniform() - 1)) / R));
  return mesh;
}

}  // namespace mf::test
