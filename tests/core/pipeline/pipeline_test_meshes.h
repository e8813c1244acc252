// The example meshes the pipeline suites load by name.
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "core/mesh/load_mesh.h"
#include "test_meshes.h"

namespace mf::test {

// examples/meshes/<name>, loaded; a failed load fails the calling test.
inline Mesh loadExample(const std::string& name) {
  LoadMeshResult r = loadMeshFromFile(examplesDir() + "/" + name);
  EXPECT_TRUE(r.status.ok()) << name << ": " << r.status.message;
  return r.mesh;
}

}  // namespace mf::test
