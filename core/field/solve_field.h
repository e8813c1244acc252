// solveField: the smoothest N-RoSy field (paper Sec. 4.3, N-vector fields Sec. 5.2) in a given
// connection, with soft alignment constraints.
#pragma once
#include <vector>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/field/connection.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"

namespace mf {

struct DirectionConstraint {
  int face = -1;
  Vec2 direction;       // in B̄_face coordinates (projected, unit in g-bar); converted with toBasis
  double weight = 1;    // multiplies w_a
};

struct FieldOptions {
  int symmetry = 4;                 // N >= 1
  double alignment_weight = 1e3;    // w_a, relative to the (area-normalised) smoothness term
  bool align_boundary = false;      // add boundary-tangent constraints on boundary faces
};

struct Singularity {
  int vertex = -1;
  int index = 0;        // in units of 1/N: the field turns by 2π·index/N around the vertex
  bool boundary = false;
};

struct FrameField {
  int symmetry = 4;
  FaceData<double> angle;           // α_t: angle of the first vector in the field basis (Connection::toBasis)
  FaceData<std::array<Vec2, 2>> frame;  // F_t columns in B̄_t coordinates: toBasis⁻¹·Rot(α_t)·e1, toBasis⁻¹·Rot(α_t + 2π/N)·e1
  std::vector<Singularity> singularities;
  VertexData<int> index;            // per vertex, units of 1/N (0 at regular vertices)
  long indexSum = 0;                // Σ index, units of 1/N: equals N·χ (Poincaré–Hopf)
};

struct FieldResult {
  Status status;
  FrameField field;
  double energy = 0;
  double seconds = 0;
};

FieldResult solveField(const Mesh& mesh, const Geometry& geometry, const Connection& connection,
                       const std::vector<DirectionConstraint>& constraints, const FieldOptions& options,
                       const ProgressCallback& progress = {});

}  // namespace mf
