// connectionCurvature: the curvature (holonomy angle) of a discrete connection at each vertex, as
// defined in core/field/connection.h: K_v = angleDefect_v + Σ_{interior edges e ∋ v} s_{v,e} (angle_e − θ̄_e),
// where s_{v,e} = +1 when a counter-clockwise turn around v crosses e from f0 to f1 (the outgoing
// halfedge of e at v is halfedge(e,1)) and −1 otherwise. K_v ≡ Σ_CCW transport angles (mod 2π) at an
// interior vertex, and Σ_v K_v = Σ_v angleDefect_v = 2πχ exactly up to rounding, because each edge's
// correction appears at its two endpoints with opposite signs (Crane et al. 2010, Trivial Connections).
// For the Levi-Civita connection of g it approximates ∫ K_g dA_g over the vertex's dual cell.
#pragma once
#include "core/common/status.h"
#include "core/field/connection.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

struct ConnectionCurvatureResult {
  Status status;
  VertexData<double> curvature;  // #V, radians
  double total = 0;              // Σ_v curvature
};

ConnectionCurvatureResult connectionCurvature(const Mesh& mesh, const Geometry& geometry,
                                              const Connection& connection);

}  // namespace mf
