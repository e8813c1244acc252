// readObj: Wavefront OBJ — `v x y z [w] [r g b]` and `f` records whose corners are `i`, `i/t`,
// `i//n` or `i/t/n`, 1-based or negative (relative to the vertices read so far). Polygons are
// fanned. Other known records (vt, vn, g, o, s, usemtl, mtllib, l, ...) are ignored; a line that is
// not a record (binary bytes, a number where a keyword belongs) is a parse_error naming the line.
#include <climits>
#include <string>
#include <vector>

#include "core/mesh/text_cursor.h"
#include "core/mesh/triangle_soup.h"

namespace mf {

namespace {
bool isKeyword(std::string_view t) {
  if (t.empty()) return false;
  for (char c : t) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return (t[0] >= 'a' && t[0] <= 'z') || (t[0] >= 'A' && t[0] <= 'Z');
}

// Leading integer of a face corner token ("12", "-3/4", "7//2"); false when malformed.
bool cornerIndex(std::string_view t, long& v) {
  std::size_t i = 0;
  bool neg = false;
  if (i < t.size() && (t[i] == '-' || t[i] == '+')) neg = t[i++] == '-';
  if (i >= t.size() || t[i] < '0' || t[i] > '9') return false;
  long acc = 0;  // 32 bits in wasm32: stop before LONG_MAX overflows
  for (; i < t.size() && t[i] >= '0' && t[i] <= '9'; ++i) {
    if (acc > (LONG_MAX - 9) / 10) return false;
    acc = acc * 10 + (t[i] - '0');
  }
  if (i < t.size() && t[i] != '/') return false;
  v = neg ? -acc : acc;
  return true;
}
}  // namespace

ReadSoupResult readObj(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options) {
  ReadSoupResult r;
  std::string text(reinterpret_cast<const char*>(data), size);
  TextCursor c(text.c_str(), text.size(), '#');
  std::vector<long> idx;
  std::size_t polygons = 0;
  while (c.skipEmptyLines()) {
    const long line = c.line();
    if (c.lineHasBinary()) {
      refuseSoup(r, "parse_error", "line " + std::to_string(line) + ": binary bytes in an OBJ file", 1, {line});
      return r;
    }
    std::string_view key = c.token();
    if (key == "v") {
      Vec3 p;
      if (!c.readDouble(p.x()) || !c.readDouble(p.y()) || !c.readDouble(p.z())) {
        refuseSoup(r, "parse_error", "line " + std::to_string(line) + ": vertex needs three numbers", 1, {line});
        return r;
      }
      r.soup.positions.push_back(p);
    } else if (key == "f") {
      idx.clear();
      const long nv = static_cast<long>(r.soup.positions.size());
      for (std::string_view t = c.token(); !t.empty(); t = c.token()) {
        long v = 0;
        if (!cornerIndex(t, v)) {
          refuseSoup(r, "parse_error",
                     "line " + std::to_string(line) + ": bad face corner '" + std::string(t.substr(0, 32)) + "'", 1,
                     {line});
          return r;
        }
        if (v == 0) {
          refuseSoup(r, "bad_index", "line " + std::to_string(line) + ": OBJ index 0 (indices start at 1)", 1,
                     {line});
          return r;
        }
        idx.push_back(v > 0 ? v - 1 : nv + v);  // negative: relative to the vertices so far
        if (idx.back() < 0) {
          refuseSoup(r, "bad_index",
                     "line " + std::to_string(line) + ": relative index " + std::to_string(v) + " before vertex 1",
                     1, {line});
          return r;
        }
      }
      if (idx.size() > 3) {
        ++polygons;
        noteRepair(r.repairs, "polygon", "polygons triangulated (fan from their first vertex)",
                   static_cast<long>(r.soup.inputFaces()));
      }
      if (!addSoupPolygon(r.soup, idx.data(), idx.size(), line)) {
        refuseSoup(r, "parse_error",
                   "line " + std::to_string(line) + ": face with " + std::to_string(idx.size()) + " corner(s)", 1,
                   {line});
        return r;
      }
      if (r.soup.triangles.size() > options.max_faces) {
        refuseSoup(r, "parse_error", "more than " + std::to_string(options.max_faces) + " triangles (max_faces)");
        return r;
      }
    } else if (!isKeyword(key)) {
      refuseSoup(r, "parse_error",
                 "line " + std::to_string(line) + ": '" + std::string(key.substr(0, 32)) + "' is not an OBJ record",
                 1, {line});
      return r;
    }
    c.nextLine();
  }
  for (auto& p : r.repairs)
    if (p.kind == "polygon") p.message = std::to_string(polygons) + " polygon(s) triangulated (fan from first vertex)";
  return r;
}

}  // namespace mf
