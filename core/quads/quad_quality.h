// measureQuadQuality: the report's quads.* keys (DESIGN.md) for an extracted quad mesh.
#pragma once
#include <cstddef>

#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/cut_graph.h"
#include "core/quads/extract_quads.h"

namespace mf {

struct QuadQuality {
  std::size_t count = 0;
  bool pureQuad = false;          // every face a quad and nothing failed to extract
  bool manifold = false;          // every edge in at most two quads, oriented consistently, one fan per vertex
  bool closed = false;            // every edge in exactly two quads
  std::size_t boundaryEdges = 0;
  std::size_t irregularVertices = 0;   // interior valence ≠ 4, boundary valence ∉ {2, 3}
  double angleDeviationMeanDeg = 0;    // mean |corner angle − the frame's own angle (or its supplement)|
  double minScaledJacobian = 0;        // min over corners of sin(angle), signed by the surface normal
  double hausdorffRel = 0;             // symmetric Hausdorff distance (sampled) / bbox diagonal
  double sizeDeviationPct = 0;         // mean |edge length / (h·frame length along it) − 1| · 100
  std::size_t repairedRegions = 0;     // regions closed by a patch instead of the grid (set by quadrangulate)
  std::size_t repairedQuads = 0;       // quads in those patches
};

QuadQuality measureQuadQuality(const Mesh& mesh, const Geometry& geometry, const CutGraph& cut, const QuadMesh& quads,
                               double gridSpacing, bool extractionClean);

// A quad's unit normal from its diagonals, flipped when it disagrees with the input normals under its
// corners (a quad folded against the input then has negative Jacobians); the input normal under its
// first corner when the diagonals are parallel.
Vec3 quadNormal(const Geometry& geometry, const QuadMesh& quads, int quad);

// The minimum over a quad's corners of its scaled Jacobian against quadNormal (a zero-length edge: 0).
double quadMinScaledJacobian(const Geometry& geometry, const QuadMesh& quads, int quad);

}  // namespace mf
