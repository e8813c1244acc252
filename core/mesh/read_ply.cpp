// readPly: Stanford PLY (Turk 1994), `format ascii 1.0`, `binary_little_endian 1.0` and
// `binary_big_endian 1.0`. Reads the `vertex` element's x, y, z (any numeric type), the `face`
// element's index list (`vertex_indices` or `vertex_index`, any count and index type; polygons
// fanned) and a `tristrips` element (index list with -1 restarts, alternate triangles flipped).
// Every other element and property is skipped. Before anything is reserved the header's counts
// are checked against the bytes after end_header (an element takes at least the size of its
// fixed properties and list counts in binary, two bytes per property in ASCII).
#include <climits>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/mesh/text_cursor.h"
#include "core/mesh/triangle_soup.h"

namespace mf {

namespace {
enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64, Invalid };

PlyType plyType(std::string_view t) {
  if (t == "char" || t == "int8") return PlyType::I8;
  if (t == "uchar" || t == "uint8") return PlyType::U8;
  if (t == "short" || t == "int16") return PlyType::I16;
  if (t == "ushort" || t == "uint16") return PlyType::U16;
  if (t == "int" || t == "int32") return PlyType::I32;
  if (t == "uint" || t == "uint32") return PlyType::U32;
  if (t == "float" || t == "float32") return PlyType::F32;
  if (t == "double" || t == "float64") return PlyType::F64;
  return PlyType::Invalid;
}

std::size_t plySize(PlyType t) {
  switch (t) {
    case PlyType::I8: case PlyType::U8: return 1;
    case PlyType::I16: case PlyType::U16: return 2;
    case PlyType::I32: case PlyType::U32: case PlyType::F32: return 4;
    case PlyType::F64: return 8;
    default: return 0;
  }
}

bool isIntegerType(PlyType t) { return t != PlyType::F32 && t != PlyType::F64; }

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType countType = PlyType::Invalid, type = PlyType::Invalid;
};
struct PlyElement {
  std::string name;
  unsigned long long count = 0;
  std::vector<PlyProperty> props;
};
enum class PlyEncoding { Ascii, BinaryLE, BinaryBE };

// Reads scalars of the body, ASCII or binary, with bounds checks; `fail` says why it stopped.
class PlyBody {
 public:
  PlyBody(PlyEncoding enc, const std::uint8_t* b, const std::uint8_t* e, const char* text, std::size_t textSize)
      : enc_(enc), p_(b), end_(e), text_(text, textSize, 0) {}

  std::size_t remaining() const { return enc_ == PlyEncoding::Ascii ? text_.remaining() : std::size_t(end_ - p_); }
  long line() const { return enc_ == PlyEncoding::Ascii ? text_.line() : 0; }
  std::size_t offset(const std::uint8_t* base) const { return std::size_t(p_ - base); }

  // 0 ok, 1 truncated, 2 malformed (ASCII token that is not a number).
  int read(PlyType t, double& v) {
    if (enc_ == PlyEncoding::Ascii) {
      if (!text_.skipEmptyLines()) return 1;
      return text_.readDouble(v) ? 0 : 2;
    }
    std::size_t n = plySize(t);
    if (std::size_t(end_ - p_) < n) return 1;
    std::uint8_t b[8];
    for (std::size_t i = 0; i < n; ++i) b[i] = enc_ == PlyEncoding::BinaryLE ? p_[i] : p_[n - 1 - i];
    p_ += n;
    switch (t) {
      case PlyType::I8: { std::int8_t x; std::memcpy(&x, b, 1); v = x; break; }
      case PlyType::U8: v = b[0]; break;
      case PlyType::I16: { std::int16_t x; std::memcpy(&x, b, 2); v = x; break; }
      case PlyType::U16: { std::uint16_t x; std::memcpy(&x, b, 2); v = x; break; }
      case PlyType::I32: { std::int32_t x; std::memcpy(&x, b, 4); v = x; break; }
      case PlyType::U32: { std::uint32_t x; std::memcpy(&x, b, 4); v = x; break; }
      case PlyType::F32: { float x; std::memcpy(&x, b, 4); v = x; break; }
      case PlyType::F64: { double x; std::memcpy(&x, b, 8); v = x; break; }
      default: return 2;
    }
    return 0;
  }
  bool ascii() const { return enc_ == PlyEncoding::Ascii; }
  void endElement() {
    if (enc_ == PlyEncoding::Ascii) text_.nextLine();
  }

 private:
  PlyEncoding enc_;
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  TextCursor text_;
};
}  // namespace

ReadSoupResult readPly(const std::uint8_t* data, std::size_t size, const LoadMeshOptions& options) {
  ReadSoupResult r;
  // ---- header: text lines up to end_header
  std::size_t pos = 0;
  long line = 0;
  auto nextHeaderLine = [&](std::string& out) {
    if (pos >= size) return false;
    std::size_t e = pos;
    while (e < size && data[e] != '\n') ++e;
    out.assign(reinterpret_cast<const char*>(data + pos), e - pos);
    if (!out.empty() && out.back() == '\r') out.pop_back();
    pos = e < size ? e + 1 : e;
    ++line;
    return true;
  };
  std::string l;
  if (!nextHeaderLine(l) || l != "ply") {
    refuseSoup(r, "parse_error", "line 1: a PLY file starts with 'ply'", 1, {1});
    return r;
  }
  PlyEncoding enc = PlyEncoding::Ascii;
  bool haveFormat = false, ended = false;
  std::vector<PlyElement> elements;
  auto fail = [&](const std::string& why) { refuseSoup(r, "parse_error", "line " + std::to_string(line) + ": " + why, 1, {line}); };
  while (nextHeaderLine(l)) {
    std::string tl(l);
    TextCursor c(tl.c_str(), tl.size(), 0);
    std::string_view key = c.token();
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      std::string_view f = c.token();
      if (f == "ascii") enc = PlyEncoding::Ascii;
      else if (f == "binary_little_endian") enc = PlyEncoding::BinaryLE;
      else if (f == "binary_big_endian") enc = PlyEncoding::BinaryBE;
      else return fail("unknown PLY format '" + std::string(f.substr(0, 32)) + "'"), r;
      haveFormat = true;
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(c.token());
      double cnt = -1;
      if (e.name.empty() || !c.readDouble(cnt) || cnt < 0 || cnt != std::floor(cnt) || cnt > 1.8e19)
        return fail("bad element line"), r;
      e.count = static_cast<unsigned long long>(cnt);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) return fail("property before any element"), r;
      PlyProperty p;
      std::string_view t = c.token();
      if (t == "list") {
        p.list = true;
        p.countType = plyType(c.token());
        p.type = plyType(c.token());
        if (p.countType == PlyType::Invalid || p.type == PlyType::Invalid || !isIntegerType(p.countType))
          return fail("bad list property types"), r;
      } else {
        p.type = plyType(t);
        if (p.type == PlyType::Invalid) return fail("unknown property type '" + std::string(t.substr(0, 32)) + "'"), r;
      }
      p.name = std::string(c.token());
      elements.back().props.push_back(p);
    } else {
      return fail("unknown header keyword '" + std::string(key.substr(0, 32)) + "'"), r;
    }
  }
  if (!ended) {
    refuseSoup(r, "truncated", "the file ends inside the PLY header (no end_header)");
    return r;
  }
  if (!haveFormat) return fail("no format line"), r;
  r.binary = enc != PlyEncoding::Ascii;

  // ---- counts against the bytes present
  const std::size_t left = size - pos;
  long double need = 0;
  for (const PlyElement& e : elements) {
    long double per = 0;
    for (const PlyProperty& p : e.props) per += r.binary ? plySize(p.list ? p.countType : p.type) : 2;
    need += per * static_cast<long double>(e.count);
  }
  if (need > static_cast<long double>(left)) {
    refuseSoup(r, "truncated",
               "header promises elements needing at least " + formatNumber(static_cast<double>(need)) +
                   " bytes but only " + std::to_string(left) + " bytes follow end_header");
    return r;
  }
  const PlyElement* vertexEl = nullptr;
  for (const PlyElement& e : elements)
    if (e.name == "vertex") vertexEl = &e;
  if (!vertexEl) {
    refuseSoup(r, "parse_error", "no vertex element in the PLY header");
    return r;
  }
  int ix = -1, iy = -1, iz = -1;
  for (std::size_t k = 0; k < vertexEl->props.size(); ++k) {
    const PlyProperty& p = vertexEl->props[k];
    if (p.list) continue;
    if (p.name == "x") ix = int(k);
    if (p.name == "y") iy = int(k);
    if (p.name == "z") iz = int(k);
  }
  if (ix < 0 || iy < 0 || iz < 0) {
    refuseSoup(r, "parse_error", "the PLY vertex element lacks x, y or z");
    return r;
  }

  // ---- body
  std::string text;
  if (!r.binary) text.assign(reinterpret_cast<const char*>(data + pos), left);
  PlyBody body(enc, data + pos, data + size, text.c_str(), text.size());
  const long lineBase = line;  // ASCII body line numbers continue the header's
  std::vector<long> idx;
  std::size_t polygons = 0;
  auto bodyWhere = [&](const std::string& el, unsigned long long i) {
    std::string s = el + " " + std::to_string(i);
    if (!r.binary) s += " (line " + std::to_string(lineBase + body.line()) + ")";
    return s;
  };
  for (const PlyElement& e : elements) {
    const bool isVertex = &e == vertexEl;
    const bool isFace = e.name == "face", isStrip = e.name == "tristrips";
    if (isVertex) r.soup.positions.reserve(e.count);
    if (isFace) r.soup.faceLine.reserve(e.count);
    for (unsigned long long i = 0; i < e.count; ++i) {
      Vec3 pnt = Vec3::Zero();
      bool haveList = false;
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const PlyProperty& p = e.props[k];
        double v = 0;
        int st = body.read(p.list ? p.countType : p.type, v);
        if (st == 0 && p.list && (v < 0 || v != std::floor(v))) st = 2;
        if (st == 0 && p.list && v * (r.binary ? plySize(p.type) : 2) > body.remaining()) st = 1;
        if (st != 0) {
          refuseSoup(r, st == 1 ? "truncated" : "parse_error",
                     (st == 1 ? "the file ends inside " : "malformed number in ") + bodyWhere(e.name, i), 1,
                     {long(i)});
          return r;
        }
        if (!p.list) {
          if (isVertex && int(k) == ix) pnt.x() = v;
          if (isVertex && int(k) == iy) pnt.y() = v;
          if (isVertex && int(k) == iz) pnt.z() = v;
          continue;
        }
        const std::size_t n = static_cast<std::size_t>(v);
        const bool wanted = (isFace || isStrip) && !haveList &&
                            (p.name == "vertex_indices" || p.name == "vertex_index");
        if (wanted) idx.resize(n);
        for (std::size_t j = 0; j < n; ++j) {
          double w = 0;
          int s2 = body.read(p.type, w);
          if (s2 == 0 && wanted && (w != std::floor(w) || std::fabs(w) > static_cast<double>(LONG_MAX))) s2 = 2;
          if (s2 != 0) {
            refuseSoup(r, s2 == 1 ? "truncated" : "parse_error",
                       (s2 == 1 ? "the file ends inside " : "bad index in ") + bodyWhere(e.name, i), 1, {long(i)});
            return r;
          }
          if (wanted) idx[j] = static_cast<long>(w);
        }
        if (!wanted) continue;
        haveList = true;
        const long faceLine = r.binary ? 0 : lineBase + body.line();
        if (isFace) {
          if (n > 3) {
            ++polygons;
            noteRepair(r.repairs, "polygon", "", static_cast<long>(r.soup.inputFaces()));
          }
          if (!addSoupPolygon(r.soup, idx.data(), n, faceLine)) {
            refuseSoup(r, "parse_error", bodyWhere(e.name, i) + " has " + std::to_string(n) + " corner(s)", 1,
                       {long(i)});
            return r;
          }
        } else {
          // Triangle strip: -1 restarts; every second triangle is flipped to keep the orientation.
          std::size_t start = 0;
          for (std::size_t j = 0; j <= n; ++j) {
            if (j < n && idx[j] >= 0) continue;
            for (std::size_t q = start + 2; q < j; ++q) {
              long t[3] = {idx[q - 2], idx[q - 1], idx[q]};
              if ((q - start) % 2 == 1) std::swap(t[0], t[1]);
              addSoupPolygon(r.soup, t, 3, faceLine);
            }
            start = j + 1;
          }
        }
        if (r.soup.triangles.size() > options.max_faces) {
          refuseSoup(r, "parse_error", "more than " + std::to_string(options.max_faces) + " triangles (max_faces)");
          return r;
        }
      }
      if (isVertex) r.soup.positions.push_back(pnt);
      if ((isFace || isStrip) && !haveList) {
        refuseSoup(r, "parse_error", "the PLY face element has no vertex_indices list");
        return r;
      }
      body.endElement();
    }
  }
  for (auto& p : r.repairs)
    if (p.kind == "polygon") p.message = std::to_string(polygons) + " polygon(s) triangulated (fan from first vertex)";
  return r;
}

}  // namespace mf
