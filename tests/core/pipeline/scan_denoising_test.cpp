// Scan denoising (scan_denoising.h): the field of a noisy sphere, designed on its Taubin-smoothed
// copy and carried back, has the 8 singularities a sphere needs instead of ~100 noise pairs; a clean
// sphere is left alone; the carried field is a field of the input (Poincaré–Hopf there, frames
// consistent with the basis and angle) and quadrangulates into a closed pure-quad mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/geometry/smooth_mesh.h"
#include "core/pipeline/run_pipeline.h"
#include "core/pipeline/scan_denoising.h"
#include "metric/noisy_sphere.h"

namespace mf {
namespace {

Design automaticDesign() {
  Design d;
  d.autos.curvature = d.autos.features = d.autos.boundary = true;
  return d;
}

// Radial noise ±0.5 h on a 5120-face unit sphere: the smoothest field in the input's own
// connection picks up ±1/4 pairs at the bumps (114 singularities measured with the automatic
// design), while the smoothed copy's field has the sphere's 8 (index sum χ = 2). The noise removed
// by 5 Taubin pairs is ~0.4 quarter turns per default quad (1,024 quads), above the 0.08 gate.
TEST(ScanDenoising, NoisySphereFieldHasTheSpheresSingularities) {
  Mesh mesh = test::noisySphere(1, 4, 0.5);
  const double quads = static_cast<double>(mesh.n_faces() / 5);
  const ScanNoise noise = measureScanNoise(mesh, taubinSmoothed(mesh, PipelineOptions{}.denoise.iterations), quads);
  EXPECT_GT(noise.turnsPerQuad, PipelineOptions{}.denoise.min_noise_turns_per_quad);
  EXPECT_LT(noise.smoothedCurvature, noise.curvature);

  PipelineOptions off;
  off.denoise.iterations = 0;
  PipelineResult raw = runPipeline(mesh, automaticDesign(), off);
  ASSERT_TRUE(raw.status.ok()) << raw.status.message;
  EXPECT_FALSE(raw.report["field"].contains("denoise"));
  ASSERT_GT(raw.field.singularities.size(), 24u) << "the noise no longer makes singularities; the test checks nothing";

  PipelineResult r = runPipeline(mesh, automaticDesign(), PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_TRUE(r.report["field"].contains("denoise"));
  EXPECT_TRUE(r.report["field"]["denoise"]["kept"].get<bool>());
  EXPECT_EQ(r.report["field"]["denoise"]["singularities_input"].get<std::size_t>(), raw.field.singularities.size());
  EXPECT_LE(r.field.singularities.size(), 24u);
  EXPECT_EQ(r.report["field"]["singularities"].get<std::size_t>(), r.field.singularities.size());
  // Poincaré–Hopf on the input, counted in the carried connection.
  EXPECT_EQ(r.field.indexSum, 4 * 2);
  EXPECT_EQ(r.report["field"]["index_sum"].get<double>(), 2.0);
  // The frames are the basis' inverse applied to the field's unit vectors (FrameField's rule), to
  // rounding: the carried basis and frames agree.
  double worst = 0;
  for (std::size_t t = 0; t < mesh.n_faces(); ++t) {
    const Mat2 Ginv = r.connection.toBasis[t].inverse();
    const Vec2 f0 = Ginv * Vec2(std::cos(r.field.angle[t]), std::sin(r.field.angle[t]));
    worst = std::max(worst, (f0 - r.field.frame[t][0]).norm() / f0.norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(ScanDenoising, CleanSphereIsLeftAlone) {
  Mesh mesh = test::noisySphere(1, 4, 0);
  const ScanNoise noise = measureScanNoise(mesh, taubinSmoothed(mesh, 5), mesh.n_faces() / 5.0);
  EXPECT_LT(noise.turnsPerQuad, 0.01);  // an icosphere's curvature is spread over its vertices already
  PipelineResult r = runPipeline(mesh, automaticDesign(), PipelineOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_FALSE(r.report["field"].contains("denoise"));
  EXPECT_EQ(r.field.singularities.size(), 8u);
}

// End to end on a smaller noisy sphere (1,280 faces, the default 256 quads): the carried field's
// parameterization and quads are on the input; the result is a closed manifold pure-quad mesh with
// fewer irregular vertices and repaired quads than the raw field's, close to the input (the bumps,
// ±0.5 of an edge, are what the straight quads cut across: Hausdorff 0.037 against the raw 0.030).
TEST(ScanDenoising, NoisySphereQuadrangulatesOnTheInput) {
  Mesh mesh = test::noisySphere(1, 3, 0.5);
  PipelineOptions o;
  o.quads = true;
  PipelineResult r = runPipeline(mesh, automaticDesign(), o);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_TRUE(r.report["field"].contains("denoise"));
  EXPECT_TRUE(r.report["field"]["denoise"]["kept"].get<bool>());
  const auto& q = r.report["quads"];
  PipelineOptions off = o;
  off.denoise.iterations = 0;
  PipelineResult raw = runPipeline(mesh, automaticDesign(), off);
  ASSERT_TRUE(raw.status.ok()) << raw.status.message;
  const auto& rq = raw.report["quads"];
  std::printf("[noisy sphere 1280] raw: %zu singularities, irregular %d, hausdorff %.4f, repaired %d; denoised: %zu, %d, %.4f, %d\n",
              raw.field.singularities.size(), rq["irregular_vertices"].get<int>(), rq["hausdorff_rel"].get<double>(),
              rq["repaired_quads"].get<int>(), r.field.singularities.size(), q["irregular_vertices"].get<int>(),
              q["hausdorff_rel"].get<double>(), q["repaired_quads"].get<int>());
  // Measured: raw 60 singularities, 40 irregular vertices, 14 repaired quads; denoised 8, 8, 0.
  EXPECT_LT(q["irregular_vertices"].get<int>(), rq["irregular_vertices"].get<int>());
  EXPECT_LE(q["irregular_vertices"].get<int>(), 24);
  EXPECT_LE(q["repaired_quads"].get<int>(), rq["repaired_quads"].get<int>());
  EXPECT_TRUE(q["pure_quad"].get<bool>());
  EXPECT_TRUE(q["manifold"].get<bool>());
  EXPECT_TRUE(q["closed"].get<bool>());
  EXPECT_LT(q["hausdorff_rel"].get<double>(), 0.05);
}

}  // namespace
}  // namespace mf
