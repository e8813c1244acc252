// readOff: Object File Format — a header keyword `[ST][C][N][4][n]OFF` (the prefixes announce
// texture coordinates, colours, normals after x y z; 4 and n other dimensions, refused unless
// n gives 3), then `#V #F #E` (on the keyword line or the next), #V vertex lines whose first three
// numbers are x y z, and #F face lines `n i_1 .. i_n [colour]` (0-based). `#` starts a comment;
// CRLF reads like LF. Header counts are checked against the bytes present before anything is
// reserved: a vertex line takes at least 6 bytes ("0 0 0\n"), a face line at least 8 ("3 0 1 2\n").
// Faces past the promised #F are read and the count repaired (header_count_mismatch).
#include <string>
#include <vector>

#include "core/mesh/text_cursor.h"
#include "core/mesh/triangle_soup.h"

namespace mf {

namespace {
constexpr std::size_t kMinVertexBytes = 6;  // "0 0 0\n"
constexpr std::size_t kMinFaceBytes = 8;    // "3 0 1 2\n"

// True when `t` is an OFF keyword; sets the coordinate dimension flag.
bool offKeyword(std::string_view t, bool& hasDim, bool& fourD, bool& binary) {
  std::size_t n = t.size();
  if (n < 3 || t.substr(n - 3) != "OFF") return false;
  std::string_view pre = t.substr(0, n - 3);
  for (char ch : pre)
    if (ch != 'S' && ch != 'T' && ch != 'C' && ch != 'N' && ch != '4' && ch != 'n') return false;
  hasDim = pre.find('n') != std::string_view::npos;
  fourD = pre.find('4') != std::string_view::npos;
  binary = false;
  return true;
}

std::string at(long line) { return "line " + std::to_string(line) + ": "; }
}  // namespace

ReadSoupResult readOff(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options) {
  ReadSoupResult r;
  std::string text(reinterpret_cast<const char*>(data), size);
  TextCursor c(text.c_str(), text.size(), '#');
  if (!c.skipEmptyLines()) {
    refuseSoup(r, "empty", "the file holds no OFF header");
    return r;
  }
  if (c.lineHasBinary()) {
    refuseSoup(r, "parse_error", at(c.line()) + "binary bytes where the OFF header belongs", 1, {c.line()});
    return r;
  }
  bool hasDim = false, fourD = false, binary = false;
  {
    // Peek: keyword or a header-less count line.
    TextCursor peek = c;
    std::string_view t = peek.token();
    if (offKeyword(t, hasDim, fourD, binary)) {
      c = peek;
      std::string_view rest = TextCursor(c).token();
      if (rest == "BINARY") {
        refuseSoup(r, "parse_error", at(c.line()) + "binary OFF is not supported", 1, {c.line()});
        return r;
      }
    } else {
      long dummy;
      if (!TextCursor(c).readLong(dummy)) {
        refuseSoup(r, "parse_error", at(c.line()) + "'" + std::string(t.substr(0, 32)) + "' is not an OFF header", 1,
                   {c.line()});
        return r;
      }
    }
  }
  if (c.atEol()) c.nextLine();
  if (fourD) {
    refuseSoup(r, "parse_error", "4D OFF vertices are not supported");
    return r;
  }
  if (!c.skipEmptyLines()) {
    refuseSoup(r, "truncated", "the file ends before the OFF counts");
    return r;
  }
  long dim = 3;
  if (hasDim && (!c.readLong(dim) || dim != 3)) {
    refuseSoup(r, "parse_error", at(c.line()) + "nOFF dimension must be 3", 1, {c.line()});
    return r;
  }
  if (hasDim && c.atEol()) {
    c.nextLine();
    c.skipEmptyLines();
  }
  long nv = 0, nf = 0, ne = 0;
  const long headerLine = c.line();
  if (!c.readLong(nv) || !c.readLong(nf) || nv < 0 || nf < 0) {
    refuseSoup(r, "parse_error", at(headerLine) + "expected vertex and face counts", 1, {headerLine});
    return r;
  }
  c.readLong(ne);  // edge count: optional and unused
  c.nextLine();
  const std::size_t left = c.remaining();
  const double need = static_cast<double>(nv) * kMinVertexBytes + static_cast<double>(nf) * kMinFaceBytes;
  if (need > static_cast<double>(left)) {
    refuseSoup(r, "truncated",
               at(headerLine) + "header promises " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                   " faces (at least " + formatNumber(need) +  // a double: may exceed any integer type
                   " bytes) but only " + std::to_string(left) + " bytes follow",
               1, {headerLine});
    return r;
  }
  if (static_cast<std::size_t>(nf) > options.max_faces) {
    refuseSoup(r, "parse_error", "header asks for " + std::to_string(nf) + " faces, more than max_faces");
    return r;
  }
  r.soup.positions.reserve(static_cast<std::size_t>(nv));
  r.soup.faceLine.reserve(static_cast<std::size_t>(nf));
  for (long i = 0; i < nv; ++i) {
    if (!c.skipEmptyLines()) {
      refuseSoup(r, "truncated",
                 "file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices", 1, {i});
      return r;
    }
    Vec3 p;
    if (!c.readDouble(p.x()) || !c.readDouble(p.y()) || !c.readDouble(p.z())) {
      refuseSoup(r, "parse_error", at(c.line()) + "vertex " + std::to_string(i) + " needs three numbers", 1,
                 {c.line()});
      return r;
    }
    r.soup.positions.push_back(p);
    c.nextLine();
  }
  std::vector<long> idx;
  std::size_t polygons = 0;
  long extra = 0;
  for (long i = 0;; ++i) {
    if (!c.skipEmptyLines()) {
      if (i < nf) {
        refuseSoup(r, "truncated", "file ends after " + std::to_string(i) + " of " + std::to_string(nf) + " faces",
                   1, {i});
        return r;
      }
      break;
    }
    const long line = c.line();
    long n = 0;
    if (!c.readLong(n)) {
      refuseSoup(r, "parse_error", at(line) + (i < nf ? "expected a face" : "unexpected data after the last face"),
                 1, {line});
      return r;
    }
    if (n < 3 || static_cast<std::size_t>(n) > c.remaining()) {
      refuseSoup(r, "parse_error", at(line) + "face with " + std::to_string(n) + " corner(s)", 1, {line});
      return r;
    }
    idx.resize(static_cast<std::size_t>(n));
    for (long k = 0; k < n; ++k)
      if (!c.readLong(idx[k])) {
        refuseSoup(r, "parse_error", at(line) + "face needs " + std::to_string(n) + " vertex indices", 1, {line});
        return r;
      }
    if (n > 3) {
      ++polygons;
      noteRepair(r.repairs, "polygon", "", static_cast<long>(r.soup.inputFaces()));
    }
    if (i >= nf) ++extra;
    addSoupPolygon(r.soup, idx.data(), idx.size(), line);
    if (r.soup.triangles.size() > options.max_faces) {
      refuseSoup(r, "parse_error", "more than " + std::to_string(options.max_faces) + " triangles (max_faces)");
      return r;
    }
    c.nextLine();
  }
  for (auto& p : r.repairs)
    if (p.kind == "polygon") p.message = std::to_string(polygons) + " polygon(s) triangulated (fan from first vertex)";
  if (extra > 0)
    r.repairs.push_back({"header_count_mismatch",
                         "header promises " + std::to_string(nf) + " faces, the file holds " +
                             std::to_string(nf + extra) + " (count fixed)",
                         static_cast<std::size_t>(extra), {headerLine}});
  return r;
}

}  // namespace mf
