// Writers used only by the mesh tests: one model in every format and encoding the loader reads,
// so a test can check that all of them load to the same mesh.
#pragma once
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"

namespace mf::test {

struct Soup {
  std::vector<std::array<double, 3>> positions;
  std::vector<std::array<int, 3>> faces;
};

inline Soup soupOf(const Mesh& m) {
  Soup s;
  for (auto v : m.vertices()) {
    auto p = m.point(v);
    s.positions.push_back({p[0], p[1], p[2]});
  }
  for (auto f : m.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : m.fv_range(f)) t[k++] = v.idx();
    s.faces.push_back(t);
  }
  return s;
}

inline std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}
inline std::string num(double x) { return fmt("%.17g", x); }  // round-trips a double exactly

inline std::string writeObj(const Soup& s) {
  std::string o = "# written by test_load_formats\n";
  for (auto& p : s.positions) o += "v " + num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
  for (auto& f : s.faces)
    o += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
  return o;
}

inline std::string writeOff(const Soup& s, bool crlf) {
  const char* nl = crlf ? "\r\n" : "\n";
  std::string o = std::string("OFF") + nl + "# comment line" + nl + std::to_string(s.positions.size()) + " " +
                  std::to_string(s.faces.size()) + " 0" + nl;
  for (auto& p : s.positions) o += num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + nl;
  for (auto& f : s.faces)
    o += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + nl;
  return o;
}

template <class T> void putBytes(std::string& o, T v, bool bigEndian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (bigEndian)
    for (std::size_t i = sizeof(T); i-- > 0;) o.push_back(static_cast<char>(b[i]));
  else
    for (std::size_t i = 0; i < sizeof(T); ++i) o.push_back(static_cast<char>(b[i]));
}

// ASCII PLY with double coordinates and an extra per-vertex property and an extra element, so
// the reader must skip what it does not use.
inline std::string writePlyAscii(const Soup& s) {
  std::string o = "ply\nformat ascii 1.0\ncomment test\nelement vertex " + std::to_string(s.positions.size()) +
                  "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
                  "element material 1\nproperty float shine\n"
                  "element face " + std::to_string(s.faces.size()) +
                  "\nproperty list uchar int vertex_indices\nproperty int flags\nend_header\n";
  for (auto& p : s.positions) o += num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + " 255\n";
  o += "0.5\n";
  for (auto& f : s.faces)
    o += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + " 7\n";
  return o;
}

// Binary PLY. Little endian: float coordinates, uchar count, int32 indices, a leading normal
// property. Big endian: double coordinates, ushort count, uint32 indices.
inline std::string writePlyBinary(const Soup& s, bool bigEndian) {
  std::string o = std::string("ply\nformat ") + (bigEndian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex " + std::to_string(s.positions.size()) + "\n";
  o += bigEndian ? "property double x\nproperty double y\nproperty double z\n"
                 : "property float nx\nproperty float x\nproperty float y\nproperty float z\n";
  o += "element face " + std::to_string(s.faces.size()) + "\n";
  o += bigEndian ? "property list ushort uint vertex_indices\n" : "property list uchar int vertex_indices\n";
  o += "end_header\n";
  for (auto& p : s.positions) {
    if (bigEndian) {
      for (double x : p) putBytes(o, x, true);
    } else {
      putBytes(o, 0.0f, false);
      for (double x : p) putBytes(o, static_cast<float>(x), false);
    }
  }
  for (auto& f : s.faces) {
    if (bigEndian) {
      putBytes(o, std::uint16_t(3), true);
      for (int v : f) putBytes(o, std::uint32_t(v), true);
    } else {
      putBytes(o, std::uint8_t(3), false);
      for (int v : f) putBytes(o, std::int32_t(v), false);
    }
  }
  return o;
}

inline std::string writeStlAscii(const Soup& s) {
  std::string o = "solid test\n";
  for (auto& f : s.faces) {
    o += "  facet normal 0 0 1\n    outer loop\n";
    for (int v : f) {
      auto& p = s.positions[v];
      o += "      vertex " + num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
    }
    o += "    endloop\n  endfacet\n";
  }
  return o + "endsolid test\n";
}

// Binary STL; the header starts with "solid" on purpose (many exporters do that).
inline std::string writeStlBinary(const Soup& s) {
  std::string o = "solid binary header";
  o.resize(80, ' ');
  putBytes(o, static_cast<std::uint32_t>(s.faces.size()), false);
  for (auto& f : s.faces) {
    for (int k = 0; k < 3; ++k) putBytes(o, 0.0f, false);
    for (int v : f)
      for (double x : s.positions[v]) putBytes(o, static_cast<float>(x), false);
    putBytes(o, std::uint16_t(0), false);
  }
  return o;
}

}  // namespace mf::test
