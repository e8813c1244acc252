// Text for messages: numbers and quoted input, so every Status message is one short, printable line.
#pragma once
#include <cstdio>
#include <string>
#include <string_view>

namespace mf {

// A number with `digits` significant digits, shortest form ("336", "1e-12"; 15 digits echo a
// user's value exactly), never std::to_string's fixed six decimals ("0.000000").
inline std::string formatNumber(double v, int digits = 6) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

// Input quoted in a message: bytes outside printable ASCII, and those in `alsoEscape`, become \xNN;
// longer than maxLen, it is cut and ends in "...".
inline std::string escapeForMessage(std::string_view s, std::size_t maxLen = std::string::npos,
                                    std::string_view alsoEscape = {}) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i == maxLen) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && alsoEscape.find(static_cast<char>(c)) == std::string_view::npos) {
      out += static_cast<char>(c);
    } else {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\x%02x", c);
      out += buffer;
    }
  }
  return out;
}

}  // namespace mf
