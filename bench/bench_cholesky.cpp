// bench_cholesky: the field stage's sparse factorisation, Eigen's SimplicialLDLT against our
// SupernodalCholesky (core/linalg), on the complex Hermitian smoothness system of each mesh
// (assembleFieldSystem of solve_field.h with the Euclidean connection, N = 4, shifted by 1e-8),
// side by side in one run, medians of N:
//   {"bench":"cholesky","mesh":"igea.obj","unknowns":268686,"runs":3,"simplicial_s":…,"supernodal_s":…,
//    "ratio":…,"simplicial_entries":…,"supernodal_entries":…,"supernodes":…,"max_difference":…,
//    "supernodal_1thread_s":…,"threads_used":…,"nd_s":…,"amd_fill":…,"nd_fill":…,"amd_flops":…,"nd_flops":…,
//    "*_cpu_s":…,"analysis_1thread_s":…,"factorize_1thread_s":…,"baseline_kernels_1thread_s":…,"isa":"avx2+fma"}
// supernodal_s is the default (minimum degree, 2 threads natively); supernodal_1thread_s the same on
// one thread; nd_s nested dissection by coordinate bisection of the face centroids (2 threads).
// fill = nnz(L), flops = Σ_j nnz(L_j)². Times are analysis + factorisation (what a first solve
// pays), wall clock, with the process CPU time beside them (*_cpu_s, for a loaded machine);
// max_difference compares one solve. analysis_/factorize_1thread_s split the one-thread time;
// baseline_kernels_1thread_s is one thread with CholeskyOptions::wide_kernels off (the baseline
// instruction set's dense kernels), isa the kernels the default picked (dense_kernels.h).
// --no-simplicial leaves Eigen's factorisation out (simplicial_* are then 0).
//   bench_cholesky [--runs N] [--no-simplicial] MESH...
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <complex>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "core/common/keep_freed_memory.h"
#include "core/common/timer.h"
#include "core/field/connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/linalg/dense_kernels.h"
#include "core/linalg/supernodal_cholesky.h"
#include "core/mesh/load_mesh.h"

namespace {
using Complex = std::complex<double>;
using Sparse = Eigen::SparseMatrix<Complex, Eigen::ColMajor, int>;

// CPU time of the whole process (all threads), seconds.
double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  int runs = 3;
  bool withSimplicial = true;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--no-simplicial")) withSimplicial = false;
    else if (argv[i][0] == '-') { std::fprintf(stderr, "usage: bench_cholesky [--runs N] [--no-simplicial] MESH...\n"); return 2; }
    else meshes.push_back(argv[i]);
  }
  if (meshes.empty()) { std::fprintf(stderr, "usage: bench_cholesky [--runs N] MESH...\n"); return 2; }
  int failures = 0;
  for (const std::string& path : meshes) {
    const std::string name = path.substr(path.find_last_of('/') + 1);
    mf::LoadMeshResult loaded = mf::loadMeshFromFile(path);
    mf::GeometryOptions noCurvature;
    noCurvature.curvature_tensor = false;  // the bench reads no curvature: spare the ball
    mf::GeometryResult g = loaded.status.ok() ? mf::computeGeometry(loaded.mesh, noCurvature) : mf::GeometryResult{};
    if (!loaded.status.ok() || !g.status.ok()) {
      std::printf("{\"bench\":\"cholesky\",\"mesh\":\"%s\",\"error\":\"%s\"}\n", name.c_str(),
                  (loaded.status.ok() ? g.status : loaded.status).message.c_str());
      ++failures;
      continue;
    }
    const mf::Mesh& mesh = loaded.mesh;
    const int F = static_cast<int>(mesh.n_faces());
    mf::FieldSystemResult system =
        mf::assembleFieldSystem(mesh, g.geometry, mf::euclideanConnection(g.geometry), 4, std::vector<double>(F, 1e-8));
    if (!system.status.ok()) {
      std::printf("{\"bench\":\"cholesky\",\"mesh\":\"%s\",\"error\":\"%s\"}\n", name.c_str(), system.status.message.c_str());
      ++failures;
      continue;
    }
    const Sparse& P = system.matrix;
    Eigen::VectorXcd b = Eigen::VectorXcd::Ones(F);
    std::vector<double> simplicial, supernodal, serial, nd, simplicialCpu, supernodalCpu, serialCpu, ndCpu;
    std::vector<double> serialAnalysis, serialFactor, baseline, baselineCpu;
    Eigen::VectorXcd xs, xn;
    long simplicialEntries = 0, supernodalEntries = 0, amdFill = 0, ndFill = 0;
    double amdFlops = 0, ndFlops = 0;
    int supernodes = 0, threadsUsed = 0;
    bool ok = true;
    auto timed = [&](std::vector<double>& wall, std::vector<double>& cpu, auto&& f) {
      const double c0 = cpuSeconds();
      mf::Timer t;
      f();
      wall.push_back(t.seconds());
      cpu.push_back(cpuSeconds() - c0);
    };
    for (int r = 0; r < runs && ok; ++r) {
      if (withSimplicial) timed(simplicial, simplicialCpu, [&] {
        Eigen::SimplicialLDLT<Sparse> ldlt(P);
        ok = ldlt.info() == Eigen::Success;
        if (r == 0) { xs = ldlt.solve(b); simplicialEntries = ldlt.matrixL().nestedExpression().nonZeros(); }
      });
      timed(supernodal, supernodalCpu, [&] {
        mf::SupernodalCholesky<Complex> chol;
        ok = ok && chol.compute(P).ok();
        if (r == 0) {
          xn = chol.solve(b);
          supernodalEntries = chol.storedEntries();
          supernodes = chol.supernodes();
          amdFill = chol.factorEntries();
          amdFlops = chol.factorFlops();
          threadsUsed = chol.threadsUsed();
        }
      });
      timed(serial, serialCpu, [&] {
        mf::CholeskyOptions o;
        o.threads = 1;
        mf::SupernodalCholesky<Complex> chol(o);
        mf::Timer t;
        ok = ok && chol.analyzePattern(P).ok();
        serialAnalysis.push_back(t.seconds());
        ok = ok && chol.factorize(P).ok();
        serialFactor.push_back(t.seconds() - serialAnalysis.back());
      });
      timed(baseline, baselineCpu, [&] {
        mf::CholeskyOptions o;
        o.threads = 1;
        o.wide_kernels = false;
        mf::SupernodalCholesky<Complex> chol(o);
        ok = ok && chol.compute(P).ok();
        if (r == 0 && !withSimplicial) xs = chol.solve(b);  // the reference of max_difference
      });
      timed(nd, ndCpu, [&] {
        mf::CholeskyOptions o;
        o.ordering = mf::CholeskyOrdering::NestedDissection;
        mf::SupernodalCholesky<Complex> chol(o);
        ok = ok && chol.analyzePattern(P, g.geometry.centroid).ok() && chol.factorize(P).ok();
        if (r == 0) { ndFill = chol.factorEntries(); ndFlops = chol.factorFlops(); }
      });
    }
    if (!ok) {
      std::printf("{\"bench\":\"cholesky\",\"mesh\":\"%s\",\"error\":\"factorisation failed\"}\n", name.c_str());
      ++failures;
      continue;
    }
    if (!withSimplicial) simplicial = simplicialCpu = {0.0};
    const double a = median(simplicial), s = median(supernodal);
    std::printf("{\"bench\":\"cholesky\",\"mesh\":\"%s\",\"unknowns\":%d,\"runs\":%d,\"simplicial_s\":%.4f,"
                "\"supernodal_s\":%.4f,\"ratio\":%.2f,\"simplicial_entries\":%ld,\"supernodal_entries\":%ld,"
                "\"supernodes\":%d,\"max_difference\":%.3g,\"supernodal_1thread_s\":%.4f,\"threads_used\":%d,"
                "\"nd_s\":%.4f,\"amd_fill\":%ld,\"nd_fill\":%ld,\"amd_flops\":%.4g,\"nd_flops\":%.4g,"
                "\"simplicial_cpu_s\":%.4f,\"supernodal_cpu_s\":%.4f,\"supernodal_1thread_cpu_s\":%.4f,\"nd_cpu_s\":%.4f,"
                "\"analysis_1thread_s\":%.4f,\"factorize_1thread_s\":%.4f,\"baseline_kernels_1thread_s\":%.4f,"
                "\"baseline_kernels_1thread_cpu_s\":%.4f,\"isa\":\"%s\"}\n",
                name.c_str(), F, runs, a, s, a / s, simplicialEntries + F, supernodalEntries, supernodes,
                (xs - xn).cwiseAbs().maxCoeff() / xs.cwiseAbs().maxCoeff(), median(serial), threadsUsed, median(nd),
                amdFill, ndFill, amdFlops, ndFlops, median(simplicialCpu), median(supernodalCpu), median(serialCpu),
                median(ndCpu), median(serialAnalysis), median(serialFactor), median(baseline), median(baselineCpu),
                mf::dense::isaName(mf::dense::bestIsa()));
    std::fflush(stdout);
  }
  return failures ? 1 : 0;
}
