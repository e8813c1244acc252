// TextCursor: a line-aware tokenizer over a NUL-terminated text buffer, shared by the OBJ, OFF,
// ASCII PLY and ASCII STL parsers. Lines end at '\n'; '\r' counts as blank space, so CRLF
// files read like LF files. Every call consumes input or reports failure, so loops over it end.
// Internal to core/mesh.
#pragma once
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <string>
#include <string_view>

namespace mf {

class TextCursor {
 public:
  // `text` must stay alive and end with a NUL (std::string::c_str()).
  TextCursor(const char* text, std::size_t size, char comment) : p_(text), end_(text + size), comment_(comment) {}

  long line() const { return line_; }
  bool atEnd() const { return p_ >= end_; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

  // Skips blanks; true when the rest of the line is empty or a comment.
  bool atEol() {
    skipBlanks();
    return p_ >= end_ || *p_ == '\n' || (comment_ && *p_ == comment_);
  }
  // Moves past the end of the current line.
  void nextLine() {
    while (p_ < end_ && *p_ != '\n') ++p_;
    if (p_ < end_) {
      ++p_;
      ++line_;
    }
  }
  // Skips empty and comment-only lines; true when a line with content is next.
  bool skipEmptyLines() {
    while (p_ < end_) {
      if (!atEol()) return true;
      nextLine();
    }
    return false;
  }
  // Next blank-separated token on this line (empty at end of line).
  std::string_view token() {
    if (atEol()) return {};
    const char* b = p_;
    while (p_ < end_ && !isBlank(*p_) && *p_ != '\n' && !(comment_ && *p_ == comment_)) ++p_;
    return std::string_view(b, static_cast<std::size_t>(p_ - b));
  }
  // Reads a number on this line; false (nothing consumed) when the next token is not one.
  bool readDouble(double& x) {
    if (atEol()) return false;
    char* e = nullptr;
    x = std::strtod(p_, &e);
    if (e == p_ || e > end_ || !endsToken(e)) return false;
    p_ = e;
    return true;
  }
  // Reads a decimal integer (optional sign) on this line; false on overflow or a non-integer.
  bool readLong(long& v) {
    if (atEol()) return false;
    const char* q = p_;
    bool neg = false;
    if (*q == '+' || *q == '-') neg = *q++ == '-';
    if (q >= end_ || *q < '0' || *q > '9') return false;
    unsigned long long acc = 0;
    while (q < end_ && *q >= '0' && *q <= '9') {
      acc = acc * 10 + static_cast<unsigned>(*q - '0');
      if (acc > static_cast<unsigned long long>(LONG_MAX)) return false;
      ++q;
    }
    if (!endsToken(q)) return false;
    v = neg ? -static_cast<long>(acc) : static_cast<long>(acc);
    p_ = q;
    return true;
  }
  // True when the current line (from here) holds a byte that never occurs in a text mesh file.
  bool lineHasBinary() const {
    for (const char* q = p_; q < end_ && *q != '\n'; ++q) {
      unsigned char c = static_cast<unsigned char>(*q);
      if (c == 0 || (c < 32 && c != '\t' && c != '\r' && c != '\f' && c != '\v')) return true;
    }
    return false;
  }

 private:
  static bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
  bool endsToken(const char* e) const {
    return e >= end_ || isBlank(*e) || *e == '\n' || (comment_ && *e == comment_);
  }
  void skipBlanks() {
    while (p_ < end_ && isBlank(*p_)) ++p_;
  }
  const char* p_;
  const char* end_;
  char comment_;
  long line_ = 1;
};

}  // namespace mf
