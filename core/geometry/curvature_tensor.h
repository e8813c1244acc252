// computeCurvatureTensor: per-face principal curvatures and directions by the normal-cycle
// estimator of D. Cohen-Steiner and J.-M. Morvan, "Restricted Delaunay triangulations and normal
// cycle", SoCG 2003 (the estimator used for anisotropic remeshing by Alliez et al. 2003):
//
//     T(B) = 1/|B| · Σ_e β(e) |e ∩ B| ē ēᵀ
//
// over the edges e of the mesh, β(e) the signed dihedral angle (Geometry::dihedral, > 0 convex),
// ē the unit edge direction, B a neighbourhood of the face. We take B = the faces within
// options.rings vertex rings of face t (rings = 1: the faces sharing a vertex with t), grown by
// every face whose centroid lies within options.radius of t's centroid and that is reached from t
// through such faces (sharing vertices): a discrete geodesic ball, the neighbourhood the estimator
// is defined on (Cohen-Steiner & Morvan: B a ball of radius r, error O(r) + O(h/r) for a mesh of
// edge length h; Alliez et al. 2003 average it over a geodesic disk "of the order of the local
// sampling" for the same reason). A larger B averages the dihedral noise of a scan: independent
// per-edge errors σ_β on the ~(r/h)² edges in B leave a tensor error ~σ_β h/r next to the O(r)
// bias, so the radius trades resolution of the curvature against noise. radius = 0 keeps the
// fixed ring count (the project's behaviour before the radius existed). Cost: one walk per face
// over its ball (igea at the design's 0.02 · diagonal: ~370 faces per ball, ~2.7 s CPU against
// 0.1 s for one ring); the walk runs in a spatially coherent order (curvature_tensor.cpp), which
// halves it on meshes with a scattered face order (skull).
// Seeded interpolation (options.interpolate, on by default): T(B) is smooth on the scale of the
// radius, so evaluating every face's ball oversamples it. When the radius is at least four mean
// edges, the ball is evaluated at seed faces about a quarter radius apart (each face lies within
// that distance of a seed), and every face fits T as a linear function of the offset in its plane
// to the seeds within 1.5 spacings, weighted by a smooth bump of the distance (moving least
// squares, linear precision; a weighted average where the seeds do not span the plane; the face's
// own ball where no seed reaches it). igea: 26,471 seeds for 268,686 faces, 2.7 → 0.6 s CPU; the
// difference to every face's own ball is below what a 5 % change of the radius makes (p50 0.013
// against 0.016, p90 0.052 against 0.064, relative to the 95th percentile of |k|; bench_curvature),
// and against a torus's exact curvatures the interpolated tensor is as accurate as the balls
// (curvature_tensor_test.cpp). Every shared mesh but igea has fewer than four edges per radius at
// the default and keeps every face's own ball.
// We measure |e ∩ B| by splitting each edge's measure half to each of its two faces: face f carries
// M_f = ½ Σ_{e ⊂ f, interior} β(e)|e| ē ēᵀ, so edges inside B count fully and edges on the rim of B
// count half; |B| = Σ_{f∈B} |f|. At the boundary the estimate uses what is there: boundary edges
// have no dihedral angle and contribute nothing, B is whatever part of the ring exists (a boundary edge
// with tangent ē would carry curvature in the direction n × ē, across the boundary: that normal
// curvature is underestimated on faces near the boundary). T is projected onto the plane of t
// (P T P, P = I − n nᵀ) and written in B̄_t. An edge bends the surface across itself, so the
// eigenvector of T with eigenvalue λ is the principal direction of the OTHER principal curvature,
// whose value is λ: kmin = the smaller eigenvalue with the eigenvector of the larger one as its
// direction, kmax = the larger eigenvalue with the eigenvector of the smaller one.
// Signs follow the outward normal: a sphere has kmin, kmax > 0.
//
// Accuracy: for a sphere of radius R the estimate is 1/R + O(h/R²) on meshes with smoothly
// varying triangles (h: edge length); exact 1/R · (Δθ/2)/sin(Δθ/2) on a cylinder grid.
#pragma once
#include "core/common/status.h"
#include "core/common/types.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

struct CurvatureTensorOptions {
  int rings = 1;      // neighbourhood B: at least the faces within this many vertex rings of the face (>= 1)
  double radius = 0;  // and the faces reached through faces whose centroids lie within this distance (world units; 0: rings only)
  bool interpolate = true;  // balls many edges wide: evaluated at seed faces and interpolated (see above); false: every face's own ball
};

struct CurvatureTensorResult {
  Status status;
  FaceData<PrincipalCurvature> curvature;  // #F
};

// `geometry` must hold normal, e1, e2, area, centroid, dihedral and boundary for `mesh`.
CurvatureTensorResult computeCurvatureTensor(const Mesh& mesh, const Geometry& geometry,
                                             const CurvatureTensorOptions& options = {});

}  // namespace mf
