// TriangleSoup: what every mesh parser produces and validateMesh() cleans — positions and
// triangles exactly as the file gave them (polygons already fanned), plus enough provenance
// to name where a problem is (input face number and text line). Internal to core/mesh.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/common/text.h"
#include "core/common/types.h"
#include "core/mesh/load_mesh.h"

namespace mf {


struct TriangleSoup {
  std::vector<Vec3> positions;                    // #V input vertices (input numbering, 0-based)
  std::vector<std::array<long, 3>> triangles;     // #T by 3 vertex indices, not yet checked
  std::vector<long> triangleFace;                 // #T: input face number (0-based) of each triangle
  std::vector<long> faceLine;                     // #F: 1-based text line of each input face; 0 when binary
  std::size_t inputFaces() const { return faceLine.size(); }
};

// One parser's output: the soup, and the problems met while reading (a refusal sets status).
struct ReadSoupResult {
  Status status;
  TriangleSoup soup;
  bool binary = false;
  std::vector<MeshProblem> problems;  // refused
  std::vector<MeshProblem> repairs;   // repaired while reading (polygon, header_count_mismatch)
};

// Appends input face `line` (0 = binary) with `n` vertex indices `idx`, fanned from idx[0].
// Returns false when n < 3 (the caller reports a parse_error).
bool addSoupPolygon(TriangleSoup& soup, const long* idx, std::size_t n, long line);

// "face 12 (line 40)" or "face 12" — the input face number is 0-based.
std::string describeFace(const TriangleSoup& soup, long face);

// Sets `result` to a refusal of `kind` with `message`, recorded in problems as well.
void refuseSoup(ReadSoupResult& result, const std::string& kind, const std::string& message,
                std::size_t count = 1, std::vector<long> where = {});

// Adds (or bumps) the repair of `kind`; the message of the first occurrence is kept.
void noteRepair(std::vector<MeshProblem>& repairs, const std::string& kind, const std::string& message,
                long where);

// Parsers: one per format. `data` holds the whole file. They never allocate more than the data
// can describe (counts are checked against the bytes remaining first) and never loop without
// consuming input.
ReadSoupResult readObj(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options);
ReadSoupResult readOff(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options);
ReadSoupResult readPly(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options);
ReadSoupResult readStl(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options);

}  // namespace mf
