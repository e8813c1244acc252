// bench_cholesky: the field stage's sparse factorisation, Eigen's SimplicialLDLT against our
// SupernodalCholesky (core/linalg), on the complex Hermitian smoothness system of each mesh (the
// Euclidean connection, shifted as in solve_field.cpp), side by side in one run, medians of N:
//   {"bench":"cholesky","mesh":"igea.obj","unknowns":268686,"runs":3,"simplicial_s":…,"supernodal_s":…,
//    "ratio":…,"simplicial_entries":…,"supernodal_entries":…,"supernodes":…,"max_difference":…}
// Times are analysis + factorisation (what a first solve pays); max_difference compares one solve.
//   bench_cholesky [--runs N] MESH...
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <complex>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/common/timer.h"
#include "core/geometry/geometry.h"
#include "core/linalg/supernodal_cholesky.h"
#include "core/mesh/load_mesh.h"

namespace {
using Complex = std::complex<double>;
using Sparse = Eigen::SparseMatrix<Complex, Eigen::ColMajor, int>;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (argv[i][0] == '-') { std::fprintf(stderr, "usage: bench_cholesky [--runs N] MESH...\n"); return 2; }
    else meshes.push_back(argv[i]);
  }
  if (meshes.empty()) { std::fprintf(stderr, "usage: bench_cholesky [--runs N] MESH...\n"); return 2; }
  int failures = 0;
  for (const std::string& path : meshes) {
    const std::string name = path.substr(path.find_last_of('/') + 1);
    mf::LoadMeshResult loaded = mf::loadMeshFromFile(path);
    mf::GeometryResult g = loaded.status.ok() ? mf::computeGeometry(loaded.mesh) : mf::GeometryResult{};
    if (!loaded.status.ok() || !g.status.ok()) {
      std::printf("{\"bench\":\"cholesky\",\"mesh\":\"%s\",\"error\":\"%s\"}\n", name.c_str(),
                  (loaded.status.ok() ? g.status : loaded.status).message.c_str());
      ++failures;
      continue;
    }
    const mf::Mesh& mesh = loaded.mesh;
    const int F = static_cast<int>(mesh.n_faces());
    std::vector<Eigen::Triplet<Complex>> trip;
    for (auto e : mesh.edges()) {
      if (mesh.is_boundary(e)) continue;
      const int f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)).idx();
      const int f1 = mesh.face_handle(mesh.halfedge_handle(e, 1)).idx();
      const double w = std::clamp(g.geometry.length[e.idx()] / g.geometry.dualLength[e.idx()], 1e-6, 1e6);
      const Complex r = std::polar(1.0, 4 * g.geometry.thetaBar[e.idx()]);
      trip.emplace_back(f0, f0, w);
      trip.emplace_back(f1, f1, w);
      trip.emplace_back(f1, f0, -w * r);
      trip.emplace_back(f0, f1, -w * std::conj(r));
    }
    for (int t = 0; t < F; ++t) trip.emplace_back(t, t, 1e-8);
    Sparse P(F, F);
    P.setFromTriplets(trip.begin(), trip.end());
    P.makeCompressed();
    Eigen::VectorXcd b = Eigen::VectorXcd::Ones(F);
    std::vector<double> simplicial, supernodal;
    Eigen::VectorXcd xs, xn;
    long simplicialEntries = 0, supernodalEntries = 0;
    int supernodes = 0;
    bool ok = true;
    for (int r = 0; r < runs && ok; ++r) {
      mf::Timer t;
      Eigen::SimplicialLDLT<Sparse> ldlt(P);
      simplicial.push_back(t.seconds());
      ok = ldlt.info() == Eigen::Success;
      if (r == 0) { xs = ldlt.solve(b); simplicialEntries = ldlt.matrixL().nestedExpression().nonZeros(); }
      mf::Timer t2;
      mf::SupernodalCholesky<Complex> chol;
      ok = ok && chol.compute(P).ok();
      supernodal.push_back(t2.seconds());
      if (r == 0) { xn = chol.solve(b); supernodalEntries = chol.storedEntries(); supernodes = chol.supernodes(); }
    }
    if (!ok) {
      std::printf("{\"bench\":\"cholesky\",\"mesh\":\"%s\",\"error\":\"factorisation failed\"}\n", name.c_str());
      ++failures;
      continue;
    }
    const double a = median(simplicial), s = median(supernodal);
    std::printf("{\"bench\":\"cholesky\",\"mesh\":\"%s\",\"unknowns\":%d,\"runs\":%d,\"simplicial_s\":%.4f,"
                "\"supernodal_s\":%.4f,\"ratio\":%.2f,\"simplicial_entries\":%ld,\"supernodal_entries\":%ld,"
                "\"supernodes\":%d,\"max_difference\":%.3g}\n",
                name.c_str(), F, runs, a, s, a / s, simplicialEntries + F, supernodalEntries, supernodes,
                (xs - xn).cwiseAbs().maxCoeff() / xs.cwiseAbs().maxCoeff());
    std::fflush(stdout);
  }
  return failures ? 1 : 0;
}
