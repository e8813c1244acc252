// taubinSmoothed: a low-pass filtered copy of the mesh (same vertices, faces and element ids), for
// designing the field of a scanned surface on the surface without its noise (run_pipeline.h).
//
// Taubin 1995, "A signal processing approach to fair surface design": `iterations` pairs of
// uniform-Laplacian steps x ← x + λ (mean of the one ring − x) with λ = 0.5, then μ = −0.53. The
// pair damps the high frequencies (a few rings across) and, unlike plain Laplacian smoothing, keeps
// the low ones, so the shape does not shrink. Boundary vertices stay fixed (the boundary curves and
// their iso-lines are the input's). The element ids are the input's, and so are the per-face bases
// up to the small in-plane distortion of each triangle (B̄_t's e1 lies along the same first
// halfedge): faceMapToInput gives the exact linear map.
#pragma once
#include <vector>

#include "core/common/types.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

std::vector<Vec3> taubinSmoothedPositions(const Mesh& mesh, int iterations);  // per vertex id
Mesh taubinSmoothed(const Mesh& mesh, int iterations);                      // the mesh with those positions

// Per face t, the linear map of the tangent plane taking B̄_t coordinates of `from` (a mesh with the
// same faces, e.g. the smoothed copy) to B̄_t coordinates of `to`: the differential of the
// piecewise-linear map between the two triangles, C_to · C_from⁻¹ with C = [corner 1, corner 2]
// (Geometry::cornerUV, corner 0 at the origin). A frame F of `from` becomes A·F on `to`.
FaceData<Mat2> faceMapToInput(const Geometry& from, const Geometry& to);

// Σ |angle defect| over the interior vertices (the total absolute Gaussian curvature, radians),
// from the positions alone (no Geometry needed): what a scan's noise inflates and smoothing removes.
double totalAbsoluteCurvature(const Mesh& mesh, const std::vector<Vec3>& positions);
double totalAbsoluteCurvature(const Mesh& mesh);  // at the mesh's own positions

}  // namespace mf
