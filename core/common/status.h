// Status: why a stage succeeded or failed. Every stage returns one inside its Result;
// nothing in core/ throws across a stage boundary and nothing returns a bare bool.
#pragma once
#include <string>
#include <utility>

namespace mf {

// What kind of failure a Status reports. The CLI maps every code but Ok to exit 2
// (bad input) or 3 (internal), see cli/README.md.
enum class StatusCode {
  Ok = 0,
  InvalidInput,   // the mesh, design or options are wrong; the message names what and where
  NotConverged,   // an iterative solver stopped early; the best iterate is still returned
  Cancelled,      // the progress callback asked to stop
  Internal,       // a bug or an impossible state: report it
};

struct Status {
  StatusCode code = StatusCode::Ok;
  std::string message;  // one line, names the problem (and where), empty when Ok

  bool ok() const { return code == StatusCode::Ok; }
  static Status success() { return {}; }
  static Status invalid(std::string m) { return {StatusCode::InvalidInput, std::move(m)}; }
  static Status cancelled(std::string m = "cancelled") { return {StatusCode::Cancelled, std::move(m)}; }
  static Status internal(std::string m) { return {StatusCode::Internal, std::move(m)}; }
};

const char* statusCodeName(StatusCode code);

}  // namespace mf
