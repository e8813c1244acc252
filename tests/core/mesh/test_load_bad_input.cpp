// Bad input: every kind of load_mesh.h's policy, hand-written, is refused (with the kind and a
// message naming where) or repaired (with the repair reported and the mesh right); lying headers
// are refused quickly without a large allocation; messy/ files when present.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <random>

#include "core/common/timer.h"
#include "core/mesh/load_mesh.h"
#include "core/mesh/mesh_report_json.h"
#include "mesh_writers.h"
#include "test_meshes.h"

// ---- the largest single allocation made while a test runs (replaces the global operator new)
static std::atomic<std::size_t> gLargestAllocation{0};
void* operator new(std::size_t n) {
  std::size_t prev = gLargestAllocation.load(std::memory_order_relaxed);
  while (n > prev && !gLargestAllocation.compare_exchange_weak(prev, n)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

mf::LoadMeshResult loadText(const std::string& bytes, const std::string& name) {
  return mf::loadMeshFromBuffer(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), name);
}

bool hasKind(const std::vector<mf::MeshProblem>& ps, const std::string& kind) {
  for (const auto& p : ps)
    if (p.kind == kind) return true;
  return false;
}
const mf::MeshProblem* find(const std::vector<mf::MeshProblem>& ps, const std::string& kind) {
  for (const auto& p : ps)
    if (p.kind == kind) return &p;
  return nullptr;
}

// Refused with `kind` as the first problem; the status message starts with the kind.
void expectRefused(const mf::LoadMeshResult& r, const std::string& kind) {
  ASSERT_FALSE(r.status.ok()) << "expected " << kind;
  EXPECT_EQ(r.status.code, mf::StatusCode::InvalidInput);
  ASSERT_FALSE(r.report.problems.empty());
  EXPECT_EQ(r.report.problems.front().kind, kind) << r.status.message;
  EXPECT_EQ(r.status.message.rfind(kind + ": ", 0), 0u) << r.status.message;
  EXPECT_EQ(r.status.message.find('\n'), std::string::npos) << "one line";
}

// A closed, outward-oriented tetrahedron (OBJ, 1-based), χ = 2.
const std::string kTetraVertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
const std::string kTetraFaces = "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

double signedVolume(const mf::Mesh& m) {
  double v = 0;  // divergence theorem: Σ p0 · (p1 × p2) / 6, positive when outward
  for (auto f : m.faces()) {
    Eigen::Vector3d p[3];
    int k = 0;
    for (auto vh : m.fv_range(f)) {
      auto q = m.point(vh);
      p[k++] = {q[0], q[1], q[2]};
    }
    v += p[0].dot(p[1].cross(p[2])) / 6;
  }
  return v;
}

TEST(LoadBadInput, EmptyFilesAreRefusedInEveryFormat) {
  for (const char* name : {"a.obj", "a.off", "a.ply", "a.stl", "noext"}) {
    SCOPED_TRACE(name);
    expectRefused(loadText("", name), "empty");
  }
  expectRefused(loadText("# only a comment\n", "a.obj"), "empty");
  expectRefused(loadText(kTetraVertices, "a.obj"), "empty");
  expectRefused(loadText("solid x\nendsolid x\n", "a.stl"), "empty");
}

TEST(LoadBadInput, TruncatedFilesAreRefusedInEveryFormat) {
  mf::LoadMeshResult bob = mf::loadMeshFromFile(mf::test::examplesDir() + "/bob_small.obj");
  ASSERT_TRUE(bob.status.ok());
  mf::test::Soup s = mf::test::soupOf(bob.mesh);
  struct Case { std::string name, bytes; };
  std::vector<Case> cases = {{"t.off", mf::test::writeOff(s, false)},
                             {"t.ply", mf::test::writePlyAscii(s)},
                             {"t_le.ply", mf::test::writePlyBinary(s, false)},
                             {"t_be.ply", mf::test::writePlyBinary(s, true)},
                             {"t.stl", mf::test::writeStlAscii(s)},
                             {"t_bin.stl", mf::test::writeStlBinary(s)}};
  for (const Case& c : cases)
    for (double frac : {0.03, 0.5, 0.999}) {  // in the header or vertices, midway, in the last record
      SCOPED_TRACE(c.name + " cut at " + std::to_string(frac));
      std::string cut = c.bytes.substr(0, static_cast<std::size_t>(frac * c.bytes.size()));
      mf::LoadMeshResult r = loadText(cut, c.name);
      ASSERT_FALSE(r.status.ok());
      const std::string kind = r.report.problems.front().kind;
      // Counted formats know they were cut; a cut ASCII record may also read as malformed.
      EXPECT_TRUE(kind == "truncated" || kind == "parse_error") << r.status.message;
    }
  // OBJ has no counts: a cut is only detectable inside a record; a face cut to two corners is.
  std::string obj = kTetraVertices + kTetraFaces;
  expectRefused(loadText(obj.substr(0, obj.size() - 3), "t.obj"), "parse_error");
  // A binary STL cut mid-triangle.
  expectRefused(loadText(mf::test::writeStlBinary(s).substr(0, 84 + 50 * 3 + 20), "t.stl"), "truncated");
}

TEST(LoadBadInput, GarbageBytesAreRefusedInEveryFormat) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 20; ++trial) {
    std::string g(64 + 97 * trial, '\0');
    for (char& c : g) c = static_cast<char>(rng() & 0xff);
    for (const char* name : {"g.obj", "g.off", "g.ply", "g.stl", "garbage"}) {
      SCOPED_TRACE(name);
      mf::LoadMeshResult r = loadText(g, name);
      EXPECT_FALSE(r.status.ok());
      EXPECT_EQ(r.status.code, mf::StatusCode::InvalidInput) << r.status.message;
      EXPECT_FALSE(r.status.message.empty());
    }
  }
}

// Headers that promise far more than the bytes present: refused, fast, and no allocation larger
// than a small multiple of the input (1 MiB is ~10^4 times these inputs).
TEST(LoadBadInput, LyingHeadersAreRefusedWithoutAGiantAllocation) {
  std::string stl(80, ' ');
  stl += std::string("\x00\x00\x00\x80", 4);  // 2^31 triangles, little endian
  std::string stlWithData = stl + std::string(500, '\0');
  struct Case { std::string name, bytes; };
  std::vector<Case> cases = {
      {"lie.off", "OFF\n1000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"lie2.off", "OFF 4 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n"},
      {"lie.stl", stl},
      {"lie2.stl", stlWithData},
      {"lie.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 2147483648\nproperty list uchar int vertex_indices\nend_header\n" +
                      std::string(36 + 13, '\0')},
      {"lie_ascii.ply", "ply\nformat ascii 1.0\nelement vertex 1099511627776\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    gLargestAllocation = 0;
    mf::Timer timer;
    mf::LoadMeshResult r = loadText(c.bytes, c.name);
    EXPECT_LT(timer.seconds(), 0.5);
    EXPECT_LT(gLargestAllocation.load(), std::size_t(1) << 20);
    expectRefused(r, "truncated");
  }
}

TEST(LoadBadInput, NonFiniteCoordinatesAreRefusedNamingTheVertex) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999"}) {
    SCOPED_TRACE(bad);
    std::string obj = "v 0 0 0\nv 1 0 0\nv 0 " + std::string(bad) + " 0\nv 0 0 1\n" + kTetraFaces;
    mf::LoadMeshResult r = loadText(obj, "nan.obj");
    expectRefused(r, "nonfinite_coordinate");
    ASSERT_EQ(r.report.problems.front().where.size(), 1u);
    EXPECT_EQ(r.report.problems.front().where[0], 2);  // 0-based vertex index
  }
  // The same in a binary STL (float32 NaN).
  mf::test::Soup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, std::nan("")}};
  s.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  expectRefused(loadText(mf::test::writeStlBinary(s), "nan.stl"), "nonfinite_coordinate");
}

TEST(LoadBadInput, IndicesOutOfRangeAreRefusedNamingTheFace) {
  mf::LoadMeshResult r = loadText(kTetraVertices + "f 1 3 2\nf 1 2 4\nf 1 4 9\nf 2 3 4\n", "bad.obj");
  expectRefused(r, "bad_index");
  EXPECT_NE(r.status.message.find("face 2 (line 7)"), std::string::npos) << r.status.message;
  expectRefused(loadText(kTetraVertices + "f 0 1 2\n", "zero.obj"), "bad_index");
  expectRefused(loadText(kTetraVertices + "f -5 1 2\n", "neg.obj"), "bad_index");
  expectRefused(loadText("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", "neg.off"), "bad_index");
  expectRefused(loadText("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "big.off"), "bad_index");
}

TEST(LoadBadInput, DegenerateFacesAreRemoved) {
  // A repeated vertex, and a zero-area face on three collinear vertices (5 is the midpoint of
  // 1-2, so vertex 5 is left unreferenced too).
  std::string obj = kTetraVertices + "v 0.5 0 0\n" + kTetraFaces + "f 1 1 2\nf 1 2 5\n";
  mf::LoadMeshResult r = loadText(obj, "deg.obj");
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const mf::MeshProblem* d = find(r.report.repairs, "degenerate_face");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->count, 2u);
  EXPECT_EQ(d->where, (std::vector<long>{4, 5}));
  EXPECT_TRUE(hasKind(r.report.repairs, "unreferenced_vertex"));
  EXPECT_EQ(r.report.faces, 4u);
  EXPECT_EQ(r.report.vertices, 4u);
  EXPECT_EQ(r.report.euler_characteristic, 2);
}

TEST(LoadBadInput, DuplicateFacesAreRemoved) {
  mf::LoadMeshResult r = loadText(kTetraVertices + kTetraFaces + "f 3 2 1\n", "dup.obj");
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const mf::MeshProblem* d = find(r.report.repairs, "duplicate_face");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->count, 1u);
  EXPECT_EQ(d->where, (std::vector<long>{4}));
  EXPECT_EQ(r.report.faces, 4u);
  EXPECT_EQ(r.report.boundary_loops, 0u);
}

TEST(LoadBadInput, UnreferencedVerticesAreRemovedAndDoNotWidenTheBox) {
  mf::LoadMeshResult r = loadText(kTetraVertices + "v 100 100 100\n" + kTetraFaces, "unref.obj");
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const mf::MeshProblem* u = find(r.report.repairs, "unreferenced_vertex");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->where, (std::vector<long>{4}));
  EXPECT_EQ(r.report.vertices, 4u);
  EXPECT_DOUBLE_EQ(r.report.bbox_diagonal, std::sqrt(3.0));  // the unit cube's diagonal
}

TEST(LoadBadInput, PolygonsAreTriangulated) {
  const std::string cube =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
      "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  mf::LoadMeshResult r = loadText(cube, "cube.obj");
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const mf::MeshProblem* p = find(r.report.repairs, "polygon");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->count, 6u);
  EXPECT_EQ(r.report.faces, 12u);
  EXPECT_EQ(r.report.euler_characteristic, 2);
  EXPECT_NEAR(signedVolume(r.mesh), 1.0, 1e-12);  // the unit cube, outward
}

TEST(LoadBadInput, FlippedFacesAreReorientedToTheirComponentsFirstFace) {
  // Face 2 is written inside-out; the first face is outward, so after repair the volume is +1/6.
  mf::LoadMeshResult r = loadText(kTetraVertices + "f 1 3 2\nf 1 2 4\nf 1 3 4\nf 2 3 4\n", "flip.obj");
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const mf::MeshProblem* o = find(r.report.repairs, "inconsistent_orientation");
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->where, (std::vector<long>{2}));
  EXPECT_NEAR(signedVolume(r.mesh), 1.0 / 6, 1e-15);
  // The whole tetrahedron inside-out except the first face: the first face wins, 3 flipped.
  r = loadText(kTetraVertices + "f 1 3 2\nf 1 4 2\nf 1 3 4\nf 2 4 3\n", "flip3.obj");
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(find(r.report.repairs, "inconsistent_orientation")->count, 3u);
  EXPECT_NEAR(signedVolume(r.mesh), 1.0 / 6, 1e-15);
}

TEST(LoadBadInput, WithoutRepairRepairableProblemsAreRefused) {
  mf::LoadMeshOptions o;
  o.repair = false;
  std::string dup = kTetraVertices + kTetraFaces + "f 1 3 2\n";
  expectRefused(mf::loadMeshFromBuffer(reinterpret_cast<const std::uint8_t*>(dup.data()), dup.size(), "d.obj", o),
                "duplicate_face");
  std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  expectRefused(mf::loadMeshFromBuffer(reinterpret_cast<const std::uint8_t*>(quad.data()), quad.size(), "q.obj", o),
                "polygon");
}

TEST(LoadBadInput, NonManifoldEdgesAndVerticesAreRefused) {
  // Three triangles on the edge 1-2.
  mf::LoadMeshResult r =
      loadText("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n", "fin.obj");
  expectRefused(r, "nonmanifold_edge");
  EXPECT_EQ(r.report.problems.front().count, 1u);
  EXPECT_EQ(r.report.problems.front().where, (std::vector<long>{0, 1}));
  // Two triangles touching at vertex 1 only (a bow tie).
  r = loadText("v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n", "bowtie.obj");
  expectRefused(r, "nonmanifold_vertex");
  EXPECT_EQ(r.report.problems.front().where, (std::vector<long>{0}));
}

TEST(LoadBadInput, MessyMeshesAreRefusedWhenPresent) {
  auto messy = mf::test::testMeshes(mf::test::MeshSet::Messy);
  // Runs over what exists: nothing with examples only, both files with ../shared/meshes.
  EXPECT_EQ(messy.size(), mf::test::hasSharedMeshes() ? 2u : 0u);
  for (const auto& path : messy) {
    SCOPED_TRACE(path);
    std::string name = std::filesystem::path(path).filename().string();
    mf::LoadMeshResult r = mf::loadMeshFromFile(path);
    if (name == "beetle_nonmanifold.obj") {
      expectRefused(r, "nonmanifold_edge");
      EXPECT_EQ(r.report.problems.front().count, 47u);
      EXPECT_NE(r.status.message.find("47 non-manifold edge"), std::string::npos);
    } else if (name == "moebius.obj") {
      expectRefused(r, "nonorientable");
    } else {
      ADD_FAILURE() << "no expectation for " << name;
    }
  }
}

TEST(LoadBadInput, ObjCornerFormsAndNegativeIndicesReadAlike) {
  std::string plain = kTetraVertices + kTetraFaces;
  std::string forms = kTetraVertices + "vt 0 0\nvn 0 0 1\n" +
                      "f 1/1 3/1 2/1\nf 1//1 2//1 4//1\nf -4/1/1 -1/1/1 -2/1/1\nf 2 3 4\n";
  mf::LoadMeshResult a = loadText(plain, "a.obj"), b = loadText(forms, "b.obj");
  ASSERT_TRUE(a.status.ok() && b.status.ok()) << b.status.message;
  EXPECT_TRUE(b.report.repairs.empty());
  EXPECT_EQ(mf::test::soupOf(a.mesh).faces, mf::test::soupOf(b.mesh).faces);
}

TEST(LoadBadInput, OffVariantsReadAlike) {
  std::string plain = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  std::vector<std::string> variants = {
      "OFF 4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
      "# leading comment\r\nOFF\r\n\r\n4 4 6 # counts\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 1\r\n3 0 2 1\r\n3 0 1 3\r\n"
      "3 0 3 2\r\n3 1 2 3",
      "COFF\n4 4 6\n0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n0 1 0 0 255 0 255\n0 0 1 0 0 255 255\n3 0 2 1 1 0 0\n"
      "3 0 1 3\n3 0 3 2\n3 1 2 3\n",
      "NOFF\n4 4 6\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n0 0 1 0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
  };
  mf::LoadMeshResult a = loadText(plain, "a.off");
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  for (const auto& v : variants) {
    SCOPED_TRACE(v.substr(0, 20));
    mf::LoadMeshResult b = loadText(v, "b.off");
    ASSERT_TRUE(b.status.ok()) << b.status.message;
    EXPECT_EQ(mf::test::soupOf(a.mesh).faces, mf::test::soupOf(b.mesh).faces);
    EXPECT_EQ(mf::test::soupOf(a.mesh).positions, mf::test::soupOf(b.mesh).positions);
  }
  // A header that under-counts faces: the extra face is read and the count repaired.
  mf::LoadMeshResult c = loadText("OFF\n4 3 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                                  "c.off");
  ASSERT_TRUE(c.status.ok()) << c.status.message;
  EXPECT_TRUE(hasKind(c.report.repairs, "header_count_mismatch"));
  EXPECT_EQ(c.report.faces, 4u);
}

TEST(LoadBadInput, PlyTriangleStripsAreRead) {
  // The unit square as one strip 0 1 2 3 with a restart, then a second strip with the tetra's
  // remaining faces would need a different layout; a square suffices: two triangles, one boundary.
  std::string ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                    "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
                    "0 0 0\n1 0 0\n0 1 0\n1 1 0\n5 0 1 2 3 -1\n";
  mf::LoadMeshResult r = loadText(ply, "strip.ply");
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.report.faces, 2u);
  EXPECT_EQ(r.report.boundary_loops, 1u);
  EXPECT_TRUE(r.report.repairs.empty());  // alternate triangles flipped, so already consistent
}

TEST(LoadBadInput, ReportJsonHoldsTheReport) {
  mf::LoadMeshResult r = loadText(kTetraVertices + kTetraFaces + "f 1 3 2\n", "dup.obj");
  ASSERT_TRUE(r.status.ok());
  nlohmann::json j = mf::meshReportToJson(r.report);
  EXPECT_EQ(j["mesh"]["faces"], 4);
  EXPECT_EQ(j["mesh"]["vertices"], 4);
  EXPECT_EQ(j["mesh"]["edges"], 6);
  EXPECT_EQ(j["mesh"]["boundary_loops"], 0);
  EXPECT_EQ(j["mesh"]["components"], 1);
  EXPECT_EQ(j["mesh"]["euler_characteristic"], 2);
  EXPECT_EQ(j["mesh"]["genus"], 0);
  EXPECT_EQ(j["mesh"]["format"], "obj");
  EXPECT_DOUBLE_EQ(j["mesh"]["bbox_diagonal"].get<double>(), std::sqrt(3.0));
  ASSERT_EQ(j["repairs"].size(), 1u);
  EXPECT_EQ(j["repairs"][0]["kind"], "duplicate_face");
  EXPECT_EQ(j["repairs"][0]["count"], 1);
  EXPECT_EQ(j["repairs"][0]["where"], nlohmann::json::array({4}));
  EXPECT_TRUE(j["problems"].empty());
}

}  // namespace

namespace {

// Random byte edits, insertions and cuts of every format of a small model: the loader either
// loads a valid mesh or refuses it as bad input; it never crashes, hangs or reports an internal
// error (which would mean validation let through something OpenMesh refuses).
TEST(LoadBadInput, RandomlyCorruptedFilesAreLoadedOrRefusedNeverInternal) {
  mf::LoadMeshResult bob = mf::loadMeshFromFile(mf::test::examplesDir() + "/bob_small.obj");
  ASSERT_TRUE(bob.status.ok());
  mf::test::Soup s = mf::test::soupOf(bob.mesh);
  std::vector<std::pair<std::string, std::string>> files = {
      {"c.obj", mf::test::writeObj(s)},          {"c.off", mf::test::writeOff(s, true)},
      {"c.ply", mf::test::writePlyAscii(s)},     {"c_le.ply", mf::test::writePlyBinary(s, false)},
      {"c_be.ply", mf::test::writePlyBinary(s, true)}, {"c.stl", mf::test::writeStlAscii(s)},
      {"c_bin.stl", mf::test::writeStlBinary(s)}};
  std::mt19937 rng(2015);
  const char alphabet[] = "0123456789 -+.e/\n#fvnaOFFply\xff";
  std::size_t loaded = 0, refused = 0;
  for (const auto& [name, bytes] : files)
    for (int trial = 0; trial < 60; ++trial) {
      std::string m = bytes;
      const int edits = 1 + static_cast<int>(rng() % 8);
      for (int e = 0; e < edits; ++e) {
        std::size_t at = rng() % m.size();
        switch (rng() % 4) {
          case 0: m[at] = static_cast<char>(rng() & 0xff); break;
          case 1: m[at] = alphabet[rng() % (sizeof alphabet - 1)]; break;
          case 2: m.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]); break;
          case 3: m.erase(at, 1 + rng() % 16); break;
        }
        if (m.empty()) m = "x";
      }
      mf::LoadMeshResult r = loadText(m, name);
      ASSERT_NE(r.status.code, mf::StatusCode::Internal) << name << " trial " << trial << ": " << r.status.message;
      if (r.status.ok()) {
        ++loaded;
        EXPECT_EQ(r.mesh.n_faces(), r.report.faces);
        EXPECT_EQ(long(r.mesh.n_vertices()) - long(r.mesh.n_edges()) + long(r.mesh.n_faces()),
                  r.report.euler_characteristic);
      } else {
        ++refused;
        EXPECT_FALSE(r.report.problems.empty()) << r.status.message;
      }
    }
  std::printf("[corrupted] %zu loaded, %zu refused\n", loaded, refused);
}

}  // namespace

// Found by the mesh-loader fuzzer: counts whose byte estimate exceeds 2^64 were cast to an integer
// (undefined behaviour, caught by UBSan). The file must be refused as truncated, under the sanitizers too.
TEST(LoadBadInput, OffCountsBeyond64BitsAreTruncatedNotUndefined) {
  const std::string text = "\n4000000212147483648 0\n";
  auto r = mf::loadMeshFromBuffer(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), "x.off");
  EXPECT_FALSE(r.status.ok());
  ASSERT_FALSE(r.report.problems.empty());
}
