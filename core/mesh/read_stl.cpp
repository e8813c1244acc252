// readStl: STL, binary (80-byte header, uint32 triangle count, 50 bytes per triangle: normal,
// three float32 corners, uint16 attribute) and ASCII (`solid` / `facet normal` / `outer loop` /
// `vertex x y z` x3 / `endloop` / `endfacet` / `endsolid`, several solids allowed). STL stores
// corners, not shared vertices: corners are welded when their positions are equal (bitwise after
// mapping -0 to +0, no tolerance), so a cracked mesh stays cracked rather than being guessed at.
// Binary is chosen when the size is exactly 84 + 50 n; otherwise a file opening with `solid` is
// ASCII. The count is checked against the file size before anything is reserved.
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/mesh/text_cursor.h"
#include "core/mesh/triangle_soup.h"

namespace mf {

namespace {
constexpr std::size_t kStlHeader = 84;  // 80-byte comment + uint32 count
constexpr std::size_t kStlTriangle = 50;

std::uint32_t le32(const std::uint8_t* b) {
  return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
}

struct PositionKey {
  std::uint64_t a, b, c;
  bool operator==(const PositionKey& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = k.a * 0x9E3779B97F4A7C15ull;
    h ^= k.b + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h ^= k.c + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

// Welds corners with equal positions into shared vertices.
class Welder {
 public:
  explicit Welder(TriangleSoup& soup) : soup_(soup) {}
  long vertex(const Vec3& p) {
    PositionKey k{bits(p.x()), bits(p.y()), bits(p.z())};
    auto [it, inserted] = map_.try_emplace(k, static_cast<long>(soup_.positions.size()));
    if (inserted) soup_.positions.push_back(p);
    return it->second;
  }

 private:
  static std::uint64_t bits(double x) {
    x += 0.0;  // -0 -> +0
    std::uint64_t u;
    std::memcpy(&u, &x, 8);
    return u;
  }
  TriangleSoup& soup_;
  std::unordered_map<PositionKey, long, PositionHash> map_;
};

bool startsWithSolid(const std::uint8_t* d, std::size_t n) {
  std::size_t i = 0;
  while (i < n && (d[i] == ' ' || d[i] == '\t' || d[i] == '\r' || d[i] == '\n')) ++i;
  return n - i >= 5 && std::memcmp(d + i, "solid", 5) == 0;
}

ReadSoupResult readStlBinary(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options) {
  ReadSoupResult r;
  r.binary = true;
  if (size < kStlHeader) {
    refuseSoup(r, "truncated", "binary STL needs an 84-byte header, the file has " + std::to_string(size) + " bytes");
    return r;
  }
  const std::uint64_t n = le32(data + 80);
  const std::uint64_t need = kStlHeader + n * kStlTriangle;
  if (need > size) {
    refuseSoup(r, "truncated",
               "binary STL header promises " + std::to_string(n) + " triangles (" + std::to_string(need) +
                   " bytes) but the file has " + std::to_string(size) + " bytes");
    return r;
  }
  if (n > options.max_faces) {
    refuseSoup(r, "parse_error", std::to_string(n) + " triangles, more than max_faces");
    return r;
  }
  if (need < size)
    r.repairs.push_back({"header_count_mismatch",
                         std::to_string(size - need) + " byte(s) after the last of the " + std::to_string(n) +
                             " triangles ignored",
                         1, {}});
  r.soup.triangles.reserve(n);
  r.soup.faceLine.reserve(n);
  r.soup.triangleFace.reserve(n);
  Welder weld(r.soup);
  for (std::uint64_t t = 0; t < n; ++t) {
    const std::uint8_t* rec = data + kStlHeader + t * kStlTriangle + 12;  // skip the normal
    long idx[3];
    for (int k = 0; k < 3; ++k) {
      Vec3 p;
      for (int d = 0; d < 3; ++d) {
        std::uint32_t u = le32(rec + 12 * k + 4 * d);
        float f;
        std::memcpy(&f, &u, 4);
        p[d] = f;
      }
      idx[k] = weld.vertex(p);
    }
    addSoupPolygon(r.soup, idx, 3, 0);
  }
  return r;
}

ReadSoupResult readStlAscii(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options) {
  ReadSoupResult r;
  std::string text(reinterpret_cast<const char*>(data), size);
  TextCursor c(text.c_str(), text.size(), 0);
  Welder weld(r.soup);
  std::vector<long> loop;
  long facetLine = 0;
  std::size_t polygons = 0;
  enum { Outside, InSolid, InFacet, InLoop } state = Outside;
  auto fail = [&](const std::string& why) {
    refuseSoup(r, "parse_error", "line " + std::to_string(c.line()) + ": " + why, 1, {c.line()});
  };
  while (c.skipEmptyLines()) {
    if (c.lineHasBinary()) return fail("binary bytes in an ASCII STL"), r;
    std::string_view k = c.token();
    if (k == "solid" && state == Outside) {
      state = InSolid;
    } else if (k == "endsolid" && state == InSolid) {
      state = Outside;
    } else if (k == "facet" && state == InSolid) {
      state = InFacet;
      facetLine = c.line();
    } else if (k == "outer" && state == InFacet) {
      state = InLoop;
      loop.clear();
    } else if (k == "vertex" && state == InLoop) {
      Vec3 p;
      if (!c.readDouble(p.x()) || !c.readDouble(p.y()) || !c.readDouble(p.z()))
        return fail("vertex needs three numbers"), r;
      loop.push_back(weld.vertex(p));
    } else if (k == "endloop" && state == InLoop) {
      state = InFacet;
      if (loop.size() > 3) {
        ++polygons;
        noteRepair(r.repairs, "polygon", "", static_cast<long>(r.soup.inputFaces()));
      }
      if (!addSoupPolygon(r.soup, loop.data(), loop.size(), facetLine))
        return fail("facet with " + std::to_string(loop.size()) + " vertices"), r;
      if (r.soup.triangles.size() > options.max_faces) return fail("more than max_faces triangles"), r;
    } else if (k == "endfacet" && state == InFacet) {
      state = InSolid;
    } else {
      return fail("unexpected '" + std::string(k.substr(0, 32)) + "'"), r;
    }
    c.nextLine();
  }
  if (state != Outside) {
    refuseSoup(r, "truncated", "the file ends inside a " + std::string(state == InSolid ? "solid" : "facet"));
    return r;
  }
  for (auto& p : r.repairs)
    if (p.kind == "polygon") p.message = std::to_string(polygons) + " polygon(s) triangulated (fan from first vertex)";
  return r;
}
}  // namespace

ReadSoupResult readStl(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options) {
  if (size >= kStlHeader && kStlHeader + std::uint64_t(le32(data + 80)) * kStlTriangle == size)
    return readStlBinary(data, size, options);
  if (startsWithSolid(data, size)) {
    // A binary file whose header starts with "solid" but whose size disagrees: ASCII text never
    // holds NUL bytes, so those decide.
    if (std::memchr(data, 0, size) == nullptr) return readStlAscii(data, size, options);
  }
  return readStlBinary(data, size, options);
}

}  // namespace mf
