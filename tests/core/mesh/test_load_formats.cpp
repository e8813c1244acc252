// One model written in every format and encoding the loader reads (OBJ, OFF LF/CRLF, PLY ascii,
// binary little and big endian, STL ascii and binary), from a buffer, from a file and with the
// format sniffed: all load to the same mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/mesh/load_mesh.h"
#include "mesh_writers.h"
#include "test_meshes.h"

namespace {

using mf::test::Soup;

struct Variant {
  std::string name;       // file name, its extension gives the format
  std::string bytes;
  mf::MeshFormat format;
  bool binary;
  bool float32;           // coordinates stored as float32 (else exactly as doubles)
};

std::vector<Variant> variantsOf(const Soup& s) {
  using F = mf::MeshFormat;
  return {
      {"model.obj", mf::test::writeObj(s), F::Obj, false, false},
      {"model.off", mf::test::writeOff(s, false), F::Off, false, false},
      {"model_crlf.off", mf::test::writeOff(s, true), F::Off, false, false},
      {"model_ascii.ply", mf::test::writePlyAscii(s), F::Ply, false, false},
      {"model_le.ply", mf::test::writePlyBinary(s, false), F::Ply, true, true},
      {"model_be.ply", mf::test::writePlyBinary(s, true), F::Ply, true, false},
      {"model_ascii.stl", mf::test::writeStlAscii(s), F::Stl, false, false},
      {"model_binary.stl", mf::test::writeStlBinary(s), F::Stl, true, true},
  };
}

mf::LoadMeshResult loadBytes(const std::string& bytes, const std::string& name) {
  return mf::loadMeshFromBuffer(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), name);
}

// Face t of `got` has the corners of face t of `want`, up to a cyclic rotation (the face order is
// kept by every format; STL renumbers vertices by welding, the others keep their order).
// Tolerance per coordinate: 0 for formats that store doubles (written with 17 significant digits,
// which round-trips), and u·|x| with u = 2^-24, the unit roundoff of round-to-nearest float32,
// for float32 formats.
void expectSameGeometry(const Soup& want, const Soup& got, bool float32) {
  ASSERT_EQ(want.faces.size(), got.faces.size());
  const double u = float32 ? std::ldexp(1.0, -24) : 0.0;
  std::size_t mismatches = 0;
  for (std::size_t t = 0; t < want.faces.size(); ++t) {
    bool found = false;
    for (int rot = 0; rot < 3 && !found; ++rot) {
      bool all = true;
      for (int k = 0; k < 3 && all; ++k) {
        const auto& a = want.positions[want.faces[t][k]];
        const auto& b = got.positions[got.faces[t][(k + rot) % 3]];
        for (int d = 0; d < 3; ++d)
          if (std::fabs(a[d] - b[d]) > u * std::fabs(a[d])) all = false;
      }
      found = all;
    }
    if (!found) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0u);
}

class LoadFormats : public ::testing::Test {
 protected:
  void SetUp() override {
    mf::LoadMeshResult r = mf::loadMeshFromFile(mf::test::examplesDir() + "/bob_small.obj");
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    reference = r.report;
    soup = mf::test::soupOf(r.mesh);
    // bob_small's coordinates are float32 values already; an affine map makes them doubles that
    // float32 cannot hold, so the float32 variants really round (and the tolerance is exercised).
    for (auto& p : soup.positions)
      for (double& x : p) x = x / 3.0 + 0.1;
    reference.bbox_diagonal /= 3.0;
  }
  void expectSameMesh(const mf::LoadMeshResult& r, const Variant& v) {
    ASSERT_TRUE(r.status.ok()) << v.name << ": " << r.status.message;
    EXPECT_EQ(r.report.format, v.format);
    EXPECT_EQ(r.report.binary, v.binary);
    EXPECT_EQ(r.report.faces, reference.faces);
    EXPECT_EQ(r.report.vertices, reference.vertices);
    EXPECT_EQ(r.report.edges, reference.edges);
    EXPECT_EQ(r.report.boundary_loops, reference.boundary_loops);
    EXPECT_EQ(r.report.components, reference.components);
    EXPECT_EQ(r.report.euler_characteristic, reference.euler_characteristic);
    EXPECT_EQ(r.report.genus, reference.genus);
    EXPECT_TRUE(r.report.repairs.empty()) << r.report.repairs.front().message;
    // float32 rounding moves each coordinate by at most 2^-24·|x| (|x| < 1 here), so the
    // diagonal (about 0.85) by at most 2·√3·2^-24 < 1e-6 relative.
    EXPECT_NEAR(r.report.bbox_diagonal, reference.bbox_diagonal, 1e-6 * reference.bbox_diagonal);
    expectSameGeometry(soup, mf::test::soupOf(r.mesh), v.float32);
  }
  mf::MeshReport reference;
  Soup soup;
};

TEST_F(LoadFormats, EveryVariantFromABufferLoadsTheSameMesh) {
  for (const Variant& v : variantsOf(soup)) {
    SCOPED_TRACE(v.name);
    expectSameMesh(loadBytes(v.bytes, v.name), v);
  }
}

TEST_F(LoadFormats, EveryVariantSniffedWithoutExtensionLoadsTheSameMesh) {
  for (const Variant& v : variantsOf(soup)) {
    SCOPED_TRACE(v.name);
    expectSameMesh(loadBytes(v.bytes, "no_extension"), v);
  }
}

TEST_F(LoadFormats, EveryVariantFromAFileLoadsTheSameMesh) {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("mf_test_mesh_formats_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" + std::to_string(reinterpret_cast<std::uintptr_t>(this)));
  fs::create_directories(dir);
  for (const Variant& v : variantsOf(soup)) {
    SCOPED_TRACE(v.name);
    fs::path p = dir / v.name;
    { std::ofstream(p, std::ios::binary) << v.bytes; }
    expectSameMesh(mf::loadMeshFromFile(p.string()), v);
  }
  fs::remove_all(dir);
}

TEST_F(LoadFormats, UppercaseExtensionsChooseTheFormat) {
  Variant v{"MODEL.OFF", mf::test::writeOff(soup, false), mf::MeshFormat::Off, false, false};
  expectSameMesh(loadBytes(v.bytes, v.name), v);
}

}  // namespace
