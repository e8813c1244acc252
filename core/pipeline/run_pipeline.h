// runPipeline: mesh + design → geometry → constraints → metric → connection → field → (quads).
// The one call the CLI, the wasm module and the tests make. Each stage's Status stops the chain
// with its message; the report (DESIGN.md "Report JSON keys") holds every stage that ran, and
// omits the ones that did not.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/design/design.h"
#include "core/field/connection.h"
#include "core/field/solve_field.h"
#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/metric/metric.h"
#include "core/quads/quadrangulate.h"

namespace mf {

// Scan denoising (scan_denoising.h): the design on a Taubin-smoothed copy when the noise carries
// more curvature than the quad grid resolves.
struct ScanDenoisingOptions {
  int iterations = 5;                      // Taubin pairs of the smoothed copy (0: never denoise)
  double min_noise_turns_per_quad = 0.08;  // denoise when measureScanNoise's turnsPerQuad exceeds this
};

struct PipelineOptions {
  bool metric = true;     // false: Euclidean metric (g = I), skip the metric stage
  bool quads = false;     // run parameterization and quad extraction
  RefineOptions refine;   // quads: thin-strip default density and refinement for the parameterization (quadrangulate.h)
  ExtractQuadsOptions extraction;  // quads: repair and snapping onto the curves (extract_quads.h)
  Metric warmStart;       // a previous metric (same mesh) to start Gauss–Newton from; empty: start at g = ḡ
  ScanDenoisingOptions denoise;
};

struct PipelineResult {
  Status status;
  nlohmann::json report;    // DESIGN.md report keys; always an object
  Geometry geometry;
  Metric metric;            // logG per face (zero when the metric stage did not run)
  // The metric stage's per-face deviations (MetricResult::face_size_deviation_pct / face_angle_deviation_deg:
  // NaN on faces without such a constraint); empty when the metric stage did not run.
  std::vector<double> faceSizeDeviationPct, faceAngleDeviationDeg;
  Connection connection;    // the connection the field was solved in (Euclidean until the metric stage lands)
  FrameField field;
  bool hasField = false;
  QuadrangulateResult quads;  // when options.quads: the quad mesh, the seamless map, quality, problems
  bool hasQuads = false;
};

PipelineResult runPipeline(const Mesh& mesh, const Design& design, const PipelineOptions& options,
                           const ProgressCallback& progress = {});

// The field file (docs/field-format.md): per face the N vectors of the frame as 3D world vectors,
// their lengths, the metric as 3 numbers, and the singularities.
nlohmann::json fieldToJson(const Mesh& mesh, const PipelineResult& result);

}  // namespace mf
