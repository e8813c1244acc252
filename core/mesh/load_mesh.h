// loadMesh: read OBJ, OFF, PLY (ascii / binary little and big endian) and STL (ascii / binary)
// from a file or an in-memory buffer through the same parser, validate, repair what can be
// repaired and refuse the rest with a message naming the problem and where it is.
//
// Policy (one line per problem kind; MeshProblem::kind values):
//   empty                 refuse: no faces
//   parse_error           refuse: malformed record; message names the line (text) or byte offset (binary)
//   truncated             refuse: the file ends before its header's counts are read
//   header_count_mismatch repair when the body is consistent (counts fixed), refuse when data is missing
//   bad_index             refuse: a face refers to a vertex that does not exist
//   nonfinite_coordinate  refuse: NaN or Inf coordinate (names the vertex)
//   polygon               repair: polygons with more than 3 sides are triangulated (fan from vertex 0)
//   degenerate_face       repair: faces with a repeated vertex or area <= kDegenerateAreaRel * diag^2 removed
//   duplicate_face        repair: a face with the same three vertices as an earlier one is removed
//   unreferenced_vertex   repair: removed (indices compacted)
//   nonmanifold_edge      refuse: an edge with more than two faces (names edge vertices and count)
//   nonmanifold_vertex    refuse: a vertex whose faces form more than one fan
//   nonorientable         refuse: no consistent orientation exists (e.g. a Moebius strip)
//   inconsistent_orientation repair: faces flipped to agree with their component's first face
// Never allocates more than the input can hold: counts from headers are checked against the
// bytes present before any reservation.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/mesh/mesh.h"

namespace mf {

enum class MeshFormat { Unknown, Obj, Off, Ply, Stl };

struct LoadMeshOptions {
  // Relative area below which a triangle counts as degenerate: area <= rel * bboxDiagonal^2.
  double degenerate_area_rel = 1e-12;
  // Hard cap on elements so a mesh that cannot fit in wasm memory is refused up front.
  std::size_t max_faces = 20'000'000;
  bool repair = true;  // false: repairable problems are refused too
};

struct MeshProblem {
  std::string kind;          // one of the kinds listed above
  std::string message;       // human readable, names where
  std::size_t count = 0;     // how many elements have it
  // Up to 20 element indices in input numbering for tools to highlight: 0-based vertex ids
  // (nonfinite_coordinate, nonmanifold_vertex, unreferenced_vertex), vertex pairs lo, hi
  // (nonmanifold_edge), 0-based input face numbers (bad_index, degenerate_face, duplicate_face,
  // polygon, nonorientable, inconsistent_orientation), 1-based text lines (parse_error in text)
  // or 0-based element numbers (parse_error in binary, truncated).
  std::vector<long> where;
};

struct MeshReport {
  MeshFormat format = MeshFormat::Unknown;
  bool binary = false;
  std::size_t vertices = 0, faces = 0, edges = 0;
  std::size_t boundary_loops = 0, components = 0;
  long euler_characteristic = 0;
  long genus = 0;                         // sum over components of (2 - chi_c - b_c) / 2
  double bbox_diagonal = 0;
  std::vector<MeshProblem> problems;      // refused: why the load failed
  std::vector<MeshProblem> repairs;       // repaired: what was changed
};

struct LoadMeshResult {
  Status status;
  Mesh mesh;          // valid only when status.ok()
  MeshReport report;  // always filled as far as the input could be read
};

// `name` gives the format by its extension (".obj", "bunny.OFF", ...); when it has none the
// content is sniffed.
LoadMeshResult loadMeshFromBuffer(const std::uint8_t* data, std::size_t size, const std::string& name,
                                  const LoadMeshOptions& options = {});
LoadMeshResult loadMeshFromFile(const std::string& path, const LoadMeshOptions& options = {});

const char* meshFormatName(MeshFormat format);

}  // namespace mf
