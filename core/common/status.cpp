#include "core/common/status.h"

namespace mf {

const char* statusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::Ok: return "ok";
    case StatusCode::InvalidInput: return "invalid_input";
    case StatusCode::NotConverged: return "not_converged";
    case StatusCode::Cancelled: return "cancelled";
    case StatusCode::Internal: return "internal";
  }
  return "unknown";
}

}  // namespace mf
