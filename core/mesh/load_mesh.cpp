// loadMeshFromBuffer / loadMeshFromFile: format choice, then parse → validateMesh → buildMesh →
// meshTopology (see load_mesh.h for the policy).
#include "core/mesh/load_mesh.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cctype>
#include <cstring>
#include <exception>
#include <fstream>
#include <new>

#include "core/common/text.h"
#include "core/mesh/build_mesh.h"
#include "core/mesh/mesh_topology.h"
#include "core/mesh/triangle_soup.h"
#include "core/mesh/validate_mesh.h"

namespace mf {

namespace {
MeshFormat formatFromName(const std::string& name) {
  auto dot = name.find_last_of('.');
  auto slash = name.find_last_of("/\\");
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return MeshFormat::Unknown;
  std::string ext = name.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "obj") return MeshFormat::Obj;
  if (ext == "off") return MeshFormat::Off;
  if (ext == "ply") return MeshFormat::Ply;
  if (ext == "stl") return MeshFormat::Stl;
  return MeshFormat::Unknown;
}

// Guesses the format from the first bytes.
MeshFormat sniffFormat(const std::uint8_t* d, std::size_t n) {
  if (n >= 84) {
    std::uint32_t c = std::uint32_t(d[80]) | std::uint32_t(d[81]) << 8 | std::uint32_t(d[82]) << 16 |
                      std::uint32_t(d[83]) << 24;
    if (84 + 50ull * c == n) return MeshFormat::Stl;
  }
  std::size_t i = 0;
  while (i < n && std::isspace(d[i])) ++i;
  auto startsWith = [&](const char* s) {
    std::size_t l = std::strlen(s);
    return n - i >= l && std::memcmp(d + i, s, l) == 0;
  };
  if (i == 0 && (startsWith("ply\n") || startsWith("ply\r\n"))) return MeshFormat::Ply;
  if (startsWith("solid")) return MeshFormat::Stl;
  // OFF keyword: [ST][C][N][4][n]OFF
  std::size_t j = i;
  while (j < n && std::strchr("STCN4n", d[j]) && d[j]) ++j;
  if (n - j >= 3 && std::memcmp(d + j, "OFF", 3) == 0) return MeshFormat::Off;
  for (const char* k : {"v ", "f ", "vt ", "vn ", "o ", "g ", "mtllib", "usemtl", "#", "s "})
    if (startsWith(k)) return MeshFormat::Obj;
  return MeshFormat::Unknown;
}

LoadMeshResult load(const std::uint8_t* data, std::size_t size, const std::string& name,
                    const LoadMeshOptions& options) {
  LoadMeshResult r;
  MeshReport& rep = r.report;
  auto refuse = [&](const std::string& kind, const std::string& message) {
    rep.problems.push_back({kind, message, 0, {}});
    r.status = Status::invalid(kind + ": " + message);
    return r;
  };
  if (size == 0) return refuse("empty", "the file is empty");
  rep.format = formatFromName(name);
  if (rep.format == MeshFormat::Unknown) rep.format = sniffFormat(data, size);
  ReadSoupResult read;
  switch (rep.format) {
    case MeshFormat::Obj: read = readObj(data, size, options); break;
    case MeshFormat::Off: read = readOff(data, size, options); break;
    case MeshFormat::Ply: read = readPly(data, size, options); break;
    case MeshFormat::Stl: read = readStl(data, size, options); break;
    case MeshFormat::Unknown:
      return refuse("parse_error", "not a mesh format we read (OBJ, OFF, PLY, STL) by name or content");
  }
  rep.binary = read.binary;
  rep.vertices = read.soup.positions.size();
  rep.faces = read.soup.inputFaces();
  rep.problems = read.problems;
  rep.repairs = read.repairs;
  if (!read.status.ok()) {
    r.status = read.status;
    return r;
  }
  if (!options.repair && !read.repairs.empty()) {
    rep.problems.insert(rep.problems.end(), rep.repairs.begin(), rep.repairs.end());
    rep.repairs.clear();
    return r.status = Status::invalid(rep.problems.front().kind + ": " + rep.problems.front().message), r;
  }
  if (read.soup.triangles.empty())
    return refuse("empty", read.soup.positions.empty() ? "no vertices and no faces"
                                                       : std::to_string(read.soup.positions.size()) +
                                                             " vertices but no faces");
  if (read.soup.triangles.size() > options.max_faces)
    return refuse("parse_error", std::to_string(read.soup.triangles.size()) + " triangles, more than max_faces");

  ValidateMeshResult valid = validateMesh(read.soup, options);
  rep.bbox_diagonal = valid.bbox_diagonal;
  rep.problems.insert(rep.problems.end(), valid.problems.begin(), valid.problems.end());
  rep.repairs.insert(rep.repairs.end(), valid.repairs.begin(), valid.repairs.end());
  if (!valid.status.ok()) {
    r.status = valid.status;
    return r;
  }
  read = ReadSoupResult();  // free the soup before building
  BuildMeshResult built = buildMesh(valid);
  if (!built.status.ok()) {
    r.status = built.status;
    return r;
  }
  r.mesh = std::move(built.mesh);
  MeshTopology topo = meshTopology(r.mesh);
  rep.vertices = topo.vertices;
  rep.faces = topo.faces;
  rep.edges = topo.edges;
  rep.boundary_loops = topo.boundary_loops;
  rep.components = topo.components;
  rep.euler_characteristic = topo.euler_characteristic;
  rep.genus = topo.genus;
  return r;
}

}  // namespace

LoadMeshResult loadMeshFromBuffer(const std::uint8_t* data, std::size_t size, const std::string& name,
                                  const LoadMeshOptions& options) {
  try {
    LoadMeshResult r = load(data, size, name, options);
    // Messages quote tokens of the input (e.g. an unknown PLY keyword): bytes outside printable
    // ASCII become \xNN, so a message is always one printable line (found by mesh_loader_fuzzer: a
    // NUL inside a PLY header keyword ended the CLI's line early).
    r.status.message = escapeForMessage(r.status.message);
    for (auto* list : {&r.report.problems, &r.report.repairs})
      for (MeshProblem& p : *list) p.message = escapeForMessage(p.message);
    return r;
  } catch (const std::bad_alloc&) {
    LoadMeshResult r;
    r.status = Status::invalid("the mesh does not fit in memory");
    return r;
  } catch (const std::exception& e) {
    LoadMeshResult r;
    r.status = Status::internal(std::string("loading the mesh failed: ") + e.what());
    return r;
  }
}

LoadMeshResult loadMeshFromFile(const std::string& path, const LoadMeshOptions& options) {
  auto fail = [](const std::string& why) {
    LoadMeshResult r;
    r.status = Status::invalid(why);
    return r;
  };
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return fail("cannot open the file (" + std::string(std::strerror(errno)) + ")");
  if (S_ISDIR(st.st_mode)) return fail("is a directory, not a mesh file");
  std::vector<std::uint8_t> bytes;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) return fail("cannot open the file");
    // Chunked, so pipes and special files read as well as regular ones.
    constexpr std::size_t kChunk = 1 << 20;
    if (S_ISREG(st.st_mode) && st.st_size > 0) bytes.reserve(static_cast<std::size_t>(st.st_size));
    std::size_t n = 0;
    do {
      bytes.resize(n + kChunk);
      in.read(reinterpret_cast<char*>(bytes.data() + n), static_cast<std::streamsize>(kChunk));
      n += static_cast<std::size_t>(in.gcount());
    } while (in);
    if (in.bad()) return fail("cannot read the file");
    bytes.resize(n);
  } catch (const std::bad_alloc&) {
    return fail("the file does not fit in memory");
  } catch (const std::exception& e) {
    return fail(std::string("cannot read the file: ") + e.what());
  }
  return loadMeshFromBuffer(bytes.data(), bytes.size(), path, options);
}

const char* meshFormatName(MeshFormat format) {
  switch (format) {
    case MeshFormat::Obj: return "obj";
    case MeshFormat::Off: return "off";
    case MeshFormat::Ply: return "ply";
    case MeshFormat::Stl: return "stl";
    case MeshFormat::Unknown: return "unknown";
  }
  return "unknown";
}

}  // namespace mf
