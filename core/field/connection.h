// Connection: how the field stage transports tangent vectors between adjacent faces.
// The field stage only sees this struct, so the Euclidean hinge connection (this file) and the
// Levi-Civita connection of a customized metric (core/connection/metric_connection.h) plug in alike.
#pragma once
#include "core/common/types.h"
#include "core/geometry/geometry.h"

namespace mf {

struct Connection {
  // Per face: the field's basis on face t, as the matrix taking B̄_t coordinates of a tangent
  // vector to the field-basis coordinates. Identity for the Euclidean metric; G_t = sqrt(g_t) for a
  // metric g (B_t = B̄_t G_t⁻¹, so coordinates in B_t are G_t · (coordinates in B̄_t)).
  FaceData<Mat2> toBasis;
  // Per edge: transport angle from f0 = face(halfedge(e,0)) to f1 = face(halfedge(e,1)), in the
  // field bases: a vector at angle phi in basis(f0) arrives at angle phi + angle[e] in basis(f1).
  // NOT wrapped: angle[e] − thetaBar[e] is the (small) metric correction, so summing it around a
  // vertex gives the connection's curvature there exactly (Gauss–Bonnet holds to rounding).
  EdgeData<double> angle;
};

// The Levi-Civita connection of the Euclidean metric: toBasis = I, angle = thetaBar.
Connection euclideanConnection(const Geometry& geometry);

}  // namespace mf
