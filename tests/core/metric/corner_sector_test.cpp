// Corner sectors (metric_constraints.h, E_K): with the automatic curvature design, a sector of 10°–45°
// between two curve edges at a vertex where three or more meet gets angle constraints that open it to
// a right angle in g, so that the cross field turns a quarter turn there (the field rounds a sector's
// g-angle to quarter turns: below 45° to none).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/design/design.h"
#include "core/geometry/geometry.h"
#include "core/metric/metric.h"
#include "core/metric/metric_constraints.h"
#include "core/metric/optimize_metric.h"
#include "metric/metric_test_meshes.h"

namespace mf {
namespace {

// The g-angle of face t at vertex 0 (the apex) between its two edges there, in degrees.
double apexAngleInG(const Mesh& mesh, const Geometry& geo, const Metric& metric, int t) {
  Mesh::HalfedgeHandle out;
  for (auto h : mesh.fh_range(mesh.face_handle(t)))
    if (mesh.from_vertex_handle(h).idx() == 0) out = h;
  const Vec2 a = halfedgeInFace(mesh, geo, out, t);
  const Vec2 b = -halfedgeInFace(mesh, geo, mesh.prev_halfedge_handle(out), t);
  const Mat2 g = expSym(metric.logG[t]);
  return std::acos(a.dot(g * b) / std::sqrt(a.dot(g * a) * b.dot(g * b))) * 180 / kPi;
}

std::vector<int> apexFaces(const Mesh& mesh) {
  std::vector<int> out;
  for (auto f : mesh.vf_range(mesh.vertex_handle(0))) out.push_back(f.idx());
  std::sort(out.begin(), out.end());
  return out;
}

struct Book {
  Mesh mesh;
  Geometry geo;
  MetricConstraints mc;
};

Book book(double apexDeg, bool curvature = true) {
  Book b;
  b.mesh = test::makeBook(12, apexDeg);
  GeometryOptions go;
  go.curvature_tensor = curvature;
  GeometryResult g = computeGeometry(b.mesh, go);
  EXPECT_TRUE(g.status.ok()) << g.status.message;
  b.geo = g.geometry;
  Design d;
  d.autos.boundary = d.autos.features = true;
  d.autos.curvature = curvature;
  MetricConstraintsResult r = buildMetricConstraints(b.mesh, b.geo, d);
  EXPECT_TRUE(r.status.ok()) << r.status.message;
  b.mc = r.constraints;
  return b;
}

std::vector<const AngleConstraint*> corners(const MetricConstraints& mc) {
  std::vector<const AngleConstraint*> out;
  for (const AngleConstraint& a : mc.angles)
    if (a.corner) out.push_back(&a);
  return out;
}

TEST(CornerSectors, OnlyTheAcuteCornerOfThreeCurvesIsConstrained) {
  // Apex 30° on each page, the pages' corners at the crease's other end 75°, the two far corners 75°
  // between two curves only: the two apex faces, each with its two edge directions at 30°, and no
  // curvature frame there.
  Book b = book(30);
  ASSERT_EQ(b.geo.curves.size(), 5u) << "the crease and four boundary sides";
  std::vector<int> faces;
  for (const AngleConstraint* a : corners(b.mc)) {
    faces.push_back(a->face);
    EXPECT_EQ(a->cosAngle, 0.0);
    EXPECT_NEAR(std::acos(a->d1.dot(a->d2) / (a->d1.norm() * a->d2.norm())) * 180 / kPi, 30.0, 1e-9);
  }
  std::sort(faces.begin(), faces.end());
  EXPECT_EQ(faces, apexFaces(b.mesh));
  for (const LogTarget& lt : b.mc.doubles) EXPECT_FALSE(std::binary_search(faces.begin(), faces.end(), lt.face)) << lt.face;
  // 60°: the field already turns a quarter turn there. 5°: a sliver, not a corner. Without the
  // curvature design nothing holds g around the corner: no corner sectors.
  EXPECT_TRUE(corners(book(60).mc).empty());
  EXPECT_TRUE(corners(book(5).mc).empty());
  EXPECT_TRUE(corners(book(30, false).mc).empty());
}

TEST(CornerSectors, TheAcuteCornerOpensPastHalfAQuarterTurn) {
  Book b = book(30);
  const MetricResult with = optimizeMetric(b.mesh, b.geo, b.mc);
  ASSERT_TRUE(with.status.ok()) << with.status.message;
  MetricConstraints without = b.mc;
  without.angles.clear();
  for (const AngleConstraint& a : b.mc.angles)
    if (!a.corner) without.angles.push_back(a);
  const MetricResult plain = optimizeMetric(b.mesh, b.geo, without);
  ASSERT_TRUE(plain.status.ok()) << plain.status.message;
  // The field rounds the sector's g-angle to quarter turns: one quarter turn needs more than 45°.
  for (int t : apexFaces(b.mesh)) {
    const double opened = apexAngleInG(b.mesh, b.geo, with.metric, t), kept = apexAngleInG(b.mesh, b.geo, plain.metric, t);
    EXPECT_GT(opened, 45.0) << t;
    EXPECT_LT(kept, 45.0) << t;
    std::printf("[corner] apex face %d: %.1f° in g (%.1f° without the corner sector)\n", t, opened, kept);
  }
}

}  // namespace
}  // namespace mf
