// Meshes built in code for the tests (every suite links them through mf_test_meshes): from vertex/face arrays, and analytic surfaces
// (icosphere, open cylinder, planar grid, flat disk) whose curvature is known.
#pragma once
#include <array>
#include <vector>

#include "core/common/types.h"
#include "core/mesh/mesh.h"

namespace mf::test {

// A mesh from #V positions and #F by 3 vertex indices (counter-clockwise seen from outside).
Mesh makeMesh(const std::vector<Vec3>& positions, const std::vector<std::array<int, 3>>& faces);

// Icosahedron subdivided `level` times (each triangle into 4), vertices projected onto the sphere
// of radius R centred at the origin. 20·4^level faces.
Mesh icosphere(double R, int level);

// Open cylinder x² + y² = R², 0 <= z <= height: nTheta columns, nZ rows of quads, each split along
// a diagonal. Two boundary loops.
Mesh cylinder(double R, double height, int nTheta, int nZ);

// The same cylinder closed by two flat caps (a fan around a centre vertex each): a closed mesh
// whose two rim circles are sharp (90°) feature curves.
Mesh cappedCylinder(double R, double height, int nTheta, int nZ);

// Planar grid [0,sx]x[0,sy] in z = 0, nx by ny quads split along alternating diagonals, optionally
// with random in-plane jitter of the interior vertices (fraction of the cell size, fixed seed).
Mesh planarGrid(double sx, double sy, int nx, int ny, double jitter = 0);

// Flat disk of radius R in z = 0: a centre vertex, `rings` rings, ring k with nBoundary·k/rings
// vertices (rounded, >= 3); the outer ring has nBoundary vertices on the circle.
Mesh flatDisk(double R, int rings, int nBoundary);

}  // namespace mf::test
