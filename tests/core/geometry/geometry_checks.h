// Structural checks of Geometry::curves shared by the geometry tests (defined in
// feature_curves_test.cpp).
#pragma once
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf::test {

// Curves are connected chains of curve edges, cover every boundary/feature edge exactly once,
// start and end at corners unless closed, and carry a finite curveKappa exactly on their
// halfedges that have a face.
void checkCurveStructure(const Mesh& mesh, const Geometry& geometry);

}  // namespace mf::test
