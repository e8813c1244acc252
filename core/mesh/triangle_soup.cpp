#include "core/mesh/triangle_soup.h"

#include <algorithm>

namespace mf {

bool addSoupPolygon(TriangleSoup& soup, const long* idx, std::size_t n, long line) {
  if (n < 3) return false;
  long face = static_cast<long>(soup.faceLine.size());
  soup.faceLine.push_back(line);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    soup.triangles.push_back({idx[0], idx[k], idx[k + 1]});
    soup.triangleFace.push_back(face);
  }
  return true;
}

std::string describeFace(const TriangleSoup& soup, long face) {
  std::string s = "face " + std::to_string(face);
  if (face >= 0 && static_cast<std::size_t>(face) < soup.faceLine.size() && soup.faceLine[face] > 0)
    s += " (line " + std::to_string(soup.faceLine[face]) + ")";
  return s;
}

void refuseSoup(ReadSoupResult& result, const std::string& kind, const std::string& message,
                std::size_t count, std::vector<long> where) {
  if (result.status.ok()) result.status = Status::invalid(kind + ": " + message);
  result.problems.push_back({kind, message, count, std::move(where)});
}

void noteRepair(std::vector<MeshProblem>& repairs, const std::string& kind, const std::string& message,
                long where) {
  auto it = std::find_if(repairs.begin(), repairs.end(), [&](const MeshProblem& p) { return p.kind == kind; });
  if (it == repairs.end()) {
    repairs.push_back({kind, message, 1, {}});
    it = repairs.end() - 1;
  } else {
    ++it->count;
  }
  if (where >= 0 && it->where.size() < 20) it->where.push_back(where);
}

}  // namespace mf
