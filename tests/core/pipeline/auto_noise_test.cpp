// Automatic constraints on scanned (noisy) input, end to end: the curvature design of a noisy
// sphere must not fill the field with noise singularities once the curvature tensor is averaged
// over a ball (autos.curvature_radius_rel, curvature_tensor.h) and small anisotropies are taken
// for noise (autos.curvature_ratio_min, metric_constraints.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/pipeline/run_pipeline.h"
#include "metric/noisy_sphere.h"

namespace mf {
namespace {

TEST(AutoNoise, NoisySphereCurvatureDesignHasFewSingularitiesWithABallEstimate) {
  // Unit sphere, 5120 faces (h ≈ 0.066), radial noise up to ±0.15 h. A cross field on a sphere
  // needs index sum χ = 2: at least 8 singularities of index 1/4. With the one-ring tensor the
  // constraint directions are noise (see AutoCurvature.NoisySphere… in the metric suite) and the
  // field picks up pairs of ±1/4 singularities wherever the noisy directions twist. A ball of
  // radius 4h (0.27 = 7.6 % of the 3.46 diagonal) averages ~15× more faces, which leaves a mean
  // anisotropy ρ ≈ 0.3 (ratio 1.35, see the metric suite), below the default
  // curvature_ratio_min 1.5: the soft threshold makes those constraints pure sizes, and the field
  // is close to the smoothest one, whose singularity count on a sphere is 8. We ask for at most
  // 3× that (24), and check that the old estimate (one ring, every ratio kept) indeed gives more
  // (else the test checks nothing).
  Mesh mesh = test::noisySphere(1, 4, 0.15);
  auto singularities = [&](double radiusRel, double ratioMin) {
    Design d;
    d.autos.curvature = true;
    d.autos.curvature_radius_rel = radiusRel;
    d.autos.curvature_ratio_min = ratioMin;
    // The default size clamp [0.2 %, 5 %] of the diagonal would clamp the sphere's true size R
    // (29 % of the diagonal) to a constant and hide every estimate: open it around R.
    d.autos.s_min = 0.01;
    d.autos.s_max = 10;
    PipelineResult r = runPipeline(mesh, d, PipelineOptions{});
    EXPECT_TRUE(r.status.ok()) << r.status.message;
    EXPECT_EQ(r.report["field"]["index_sum"].get<double>(), 2.0);
    return r.field.singularities.size();
  };
  const std::size_t oneRing = singularities(0, 1);
  const std::size_t ball = singularities(4 * 0.066 / (2 * std::sqrt(3.0)), AutoConstraints{}.curvature_ratio_min);
  std::printf("[noisy sphere] singularities: one ring %zu, ball r = 4h %zu\n", oneRing, ball);
  ASSERT_GT(oneRing, 24u) << "the noise no longer makes singularities; the test checks nothing";
  EXPECT_LE(ball, 24u);
}

}  // namespace
}  // namespace mf
