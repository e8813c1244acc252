// libFuzzer harness: mf::parseDesign on arbitrary text, with and without a mesh face count.
// Besides the sanitizers' checks it asserts the parser's contract: a refusal has a one-line
// printable message starting "design: "; an accepted design round-trips exactly through
// designToJson (parse(toJson(d)) == d) and every face id it holds is within the face count.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/design/parse_design.h"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

void parseOnce(const std::string& text, long faceCount) {
  mf::DesignResult r = mf::parseDesign(text, faceCount);
  if (!r.status.ok()) {
    check(r.status.code == mf::StatusCode::InvalidInput);
    check(r.status.message.rfind("design: ", 0) == 0);
    for (char c : r.status.message) check(c >= 0x20 && c < 0x7f);
    return;
  }
  if (faceCount >= 0) {
    auto inRange = [&](int f) { check(f >= 0 && f < faceCount); };
    for (const auto& s : r.design.scales)
      for (int f : s.faces) inRange(f);
    for (const auto& d : r.design.directions) inRange(d.face);
    for (const auto& a : r.design.angles) inRange(a.face);
    for (const auto& f : r.design.frames) inRange(f.face);
    for (const auto& c : r.design.curves)
      for (const auto& p : c.points) inRange(p.face);
  }
  mf::DesignResult again = mf::parseDesign(mf::designToJson(r.design), faceCount);
  check(again.status.ok());
  check(again.design == r.design);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  parseOnce(text, -1);
  parseOnce(text, 48);
  return 0;
}
