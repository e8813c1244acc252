// Progress reporting and cancellation shared by every long-running stage.
#pragma once
#include <functional>
#include <string>

namespace mf {

struct Progress {
  std::string stage;    // "load", "constraints", "metric", "connection", "field", "parameterization", "quads"
  double fraction = 0;  // 0..1 within the stage
  std::string message;  // e.g. "iteration 4, energy 1.2e-3"
};

enum class ProgressAction { Continue, Cancel };

// May be empty. A stage calls it at least once per outer iteration and stops with
// StatusCode::Cancelled as soon as it returns Cancel.
using ProgressCallback = std::function<ProgressAction(const Progress&)>;

// Calls `cb` if set; true when the caller must cancel.
inline bool reportProgress(const ProgressCallback& cb, const std::string& stage, double fraction,
                           const std::string& message = {}) {
  return cb && cb(Progress{stage, fraction, message}) == ProgressAction::Cancel;
}

}  // namespace mf
