// extractQuads: the quad mesh of an integer-grid map (paper Sec. 5.1; the role libQEx plays there —
// Ebke, Bommes, Chen, Kobbelt 2013 describe the approach: integer grid points, traced iso-line
// segments between them across faces and seams, faces from the half-edge structure). Written here
// from that description.
//
//  0. The map is snapped to its integers: a vertex coordinate within 1e-6 of an integer (the
//     distance at which parameterize counts an integer condition as met) is that integer, the same
//     in every chart (carried through the transitions), so vertices on iso-lines and grid points are
//     exactly there and the result does not depend on the solve's last bits (a map moved by 1e-9 …
//     1e-7 of a cell gives the same grid: extract_quads_test, extraction_stability_test).
//  1. Grid points: every integer uv inside a face, on an edge or at a vertex, identified by where it
//     lies on the surface (a face, an edge, a vertex), so its copies in different charts coincide.
//  2. Grid edges: from every grid point, each of the directions ±u, ±v that points into one of its
//     incident faces (half-open angular sectors, so each direction is owned once) is traced for one
//     unit through faces, across edges (applying SeamlessMap's transitions) and through vertices.
//  3. Quads: half-edges pair with their twins; next(h) is the outgoing edge just clockwise of twin(h)
//     at h's end; the orbits of next are the faces. Orbits of length 4 are quads.
// Whatever cannot be built (a trace that leaves the surface, a face that is not a quad, a fold-over)
// is found with the input faces where it happens. With `repair` (the default) those regions are cut
// out and closed by valid quad patches (repairQuadHoles, repair_quad_holes.h), each reported in
// `repairs`; `problems` then lists only what is still wrong with the output (empty when it is a
// valid pure-quad mesh). Without `repair` the grid quads are returned as found, with the problems.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "core/common/types.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/quads/seamless_map.h"

namespace mf {

struct QuadMesh {
  std::vector<Vec3> positions;             // #QV
  std::vector<std::array<int, 4>> quads;   // #Q, counter-clockwise seen from outside
  std::vector<int> sourceFace;             // #QV: the input face each quad vertex lies on
  std::vector<int> patch;                  // #Q: the repair (index into the extraction's `repairs`) whose patch the
                                           // quad belongs to, -1 for the field's own grid
};

// A key for the quad mesh's edge between vertices a and b, the same both ways round.
inline std::uint64_t quadEdgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

struct QuadProblem {
  std::string kind;       // "fold_over", "trace_left_surface" (through the boundary), "trace_non_integer_end",
                          // "trace_no_grid_point", "trace_into_fold", "trace_vertex_turn", "trace_too_long",
                          // "unpaired_edge", "non_quad_face"; after repair: "repaired_region" or, for a whole
                          // component split into quads triangle by triangle, "remeshed_component" (in `repairs`),
                          // "repair_failed" (a hole left open), "topology_changed", "boundary_loop_lost"
                          // (quadTopologyProblems)
  std::string message;
  std::vector<int> faces; // input faces where it happens (up to 20)
  std::size_t count = 0;  // how many (input faces for regions; grid lines / faces otherwise)
  std::size_t quadsFilled = 0;   // repaired_region: quads of the patch that closes it
  std::size_t quadsRemoved = 0;  // repaired_region: grid quads cut out
};

struct ExtractQuadsOptions {
  bool repair = true;   // cut out bad regions and close them by valid quad patches (see above)
  int seed_rings = 1;   // vertex rings bad input faces are grown by before their quads are cut out
  bool keep_boundary_islands = true;  // RepairQuadHolesOptions::keep_boundary_islands
  bool snap_to_integers = true;       // step 0 above (false: the map as given, for comparison: bench_extract)
  bool snap_to_curves = true;         // quadrangulate: after extraction, quads moved back onto the feature
                                      // curves they left (snap_to_curves.h)
};

struct QuadExtractionResult {
  Status status;
  QuadMesh quads;
  std::vector<QuadProblem> problems;     // what is wrong with the output; empty for a valid mesh
  std::vector<QuadProblem> repairs;      // regions closed by a patch (not the field-aligned grid there)
  std::vector<QuadProblem> mapProblems;  // what was wrong with the map before the repair (the grid's own problems)
  std::size_t gridPoints = 0;
  double seconds = 0;
};

QuadExtractionResult extractQuads(const Mesh& mesh, const Geometry& geometry, const SeamlessMap& map,
                                  const ExtractQuadsOptions& options = {});

// What the quads lost of the input's topology: "boundary_loop_lost" when they have fewer boundary loops
// (a repair patch closed a hole of the input, or opened none where one was), "topology_changed" when
// their Euler characteristic differs. Boundary loops are counted as the connected components of the
// boundary edges. `repairs` name the faces (the patches' regions are where a loop can vanish).
// extractQuads appends these to `problems` after its repair.
std::vector<QuadProblem> quadTopologyProblems(const Mesh& mesh, const QuadMesh& quads,
                                              const std::vector<QuadProblem>& repairs);

}  // namespace mf
