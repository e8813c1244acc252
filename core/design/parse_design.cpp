// parseDesign / designToJson: the design file, format "metricframe-design" version 1.
// The accepted language is documented field by field in schema/README.md and, as a JSON Schema
// (draft 2020-12), in schema/design.schema.json; tests/core/design/schema_test.cpp keeps the two
// in step with this file. Symbols follow the paper (Jiang et al. 2015): λ* and ω_c (Sec. 3.4,
// λ = (1 − ω_c/100) λ*), the uniform scaling S_s (Eq. 2), directional constraints A_d / S_d
// (Sec. 3.2–3.3), double constraints (Eq. 5, Eq. 10 with the integer k), curve constraints A_c.
//
// Reading is strict: the first problem found stops the parse with a Status naming the field by
// its JSON path ("directions[3].face: ..."). Internally a small exception carries that message to
// parseDesign, which turns it (and every nlohmann exception) into a Status; nothing escapes.
#include "core/design/parse_design.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/common/text.h"

namespace mf {
namespace {

using json = nlohmann::json;

constexpr const char* kFormat = "metricframe-design";
constexpr long kVersion = 1;
// Barycentric coordinates: each ≥ −kBaryTolerance and |a + b + c − 1| ≤ kBaryTolerance. Values
// written by a tool in float32 (web picking) carry ~1e-7 relative rounding; 1e-6 admits those and
// nothing that is visibly off the face.
constexpr double kBaryTolerance = 1e-6;
// A direction is refused as zero when |d| ≤ kMinDirectionNorm (world units): below that the
// projection onto a face plane is dominated by the rounding of the caller's coordinates.
constexpr double kMinDirectionNorm = 1e-12;
// Two directions are parallel when |d1 × d2| ≤ kParallelSin |d1| |d2|, i.e. within ~1e-6 rad:
// an angle or a frame built on them would be singular to rounding (the 2×2 system of Eq. 5 / 10
// has condition number ~ 1/sin of the angle).
constexpr double kParallelSin = 1e-6;
// Nesting deeper than this is no design: refused before it can cost stack or memory.
constexpr std::size_t kMaxDepth = 32;
// Integers travel through doubles in JavaScript; larger ones are not exact there.
constexpr double kMaxExactInteger = 9007199254740992.0;  // 2^53

struct DesignError {
  std::string message;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw DesignError{path.empty() ? what : path + ": " + what};
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string at(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// Printable-ASCII rendering of user text for messages (quotes and backslashes escaped too, since
// the text is shown inside quotes), at most 40 bytes.
std::string sanitize(const std::string& s, std::size_t maxLen = 40) { return escapeForMessage(s, maxLen, "\"\\"); }
std::string quote(const std::string& s) { return "\"" + sanitize(s) + "\""; }

std::string num(double v) { return formatNumber(v, 15); }  // the user's value, exactly

// What a JSON value is, for "expected X, got Y" messages.
std::string describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return v.get<bool>() ? "true" : "false";
    case json::value_t::string: return "the string " + quote(v.get_ref<const std::string&>());
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    case json::value_t::number_integer: return std::to_string(v.get<std::int64_t>());
    case json::value_t::number_unsigned: return std::to_string(v.get<std::uint64_t>());
    case json::value_t::number_float: return num(v.get<double>());
    default: return "an unsupported value";
  }
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

using Keys = std::vector<const char*>;

// `v` must be an object whose keys are all in `allowed`; an unknown key gets the nearest allowed
// one as a suggestion when it is within two edits (and less than half the key).
void expectObject(const json& v, const std::string& path, const Keys& allowed) {
  if (!v.is_object()) fail(path, "expected an object, got " + describe(v));
  for (const auto& item : v.items()) {
    const std::string& key = item.key();
    if (std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return key == k; })) continue;
    std::string best;
    std::size_t bestD = std::numeric_limits<std::size_t>::max();
    if (key.size() <= 64) {
      for (const char* k : allowed) {
        std::size_t d = editDistance(key, k);
        if (d < bestD) bestD = d, best = k;
      }
    }
    std::string msg = "unknown key";
    if (!best.empty() && bestD <= 2 && 2 * bestD < key.size()) msg += " (did you mean " + best + "?)";
    else {
      msg += " (known keys:";
      for (const char* k : allowed) msg += std::string(" ") + k;
      msg += ")";
    }
    fail(join(path, sanitize(key)), msg);
  }
}

bool looksNonFinite(const std::string& s) {
  std::string l;
  for (char c : s)
    if (c != '+' && c != '-') l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return l == "nan" || l == "inf" || l == "infinity";
}

double number(const json& v, const std::string& path) {
  if (v.is_string() && looksNonFinite(v.get_ref<const std::string&>()))
    fail(path, "non-finite value " + quote(v.get_ref<const std::string&>()) +
                   " (NaN and infinities are refused; give a finite number)");
  if (!v.is_number()) fail(path, "expected a number, got " + describe(v));
  double x = v.get<double>();
  if (!std::isfinite(x)) fail(path, "not a finite number");
  return x;
}

long integer(const json& v, const std::string& path) {
  if (v.is_number_unsigned()) {
    std::uint64_t u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(kMaxExactInteger)) fail(path, std::to_string(u) + " is too large");
    return static_cast<long>(u);
  }
  if (v.is_number_integer()) {
    std::int64_t i = v.get<std::int64_t>();
    if (i < -static_cast<std::int64_t>(kMaxExactInteger)) fail(path, std::to_string(i) + " is too small");
    return static_cast<long>(i);
  }
  double x = number(v, path);
  if (x != std::floor(x)) fail(path, "expected an integer, got " + num(x));
  if (std::fabs(x) > kMaxExactInteger) fail(path, num(x) + " is out of the integer range");
  return static_cast<long>(x);
}

bool boolean(const json& v, const std::string& path) {
  if (!v.is_boolean()) fail(path, "expected true or false, got " + describe(v));
  return v.get<bool>();
}

const json& array(const json& v, const std::string& path) {
  if (!v.is_array()) fail(path, "expected an array, got " + describe(v));
  return v;
}

double positive(const json& v, const std::string& path, const char* what) {
  double x = number(v, path);
  if (!(x > 0)) fail(path, std::string(what) + " must be > 0, got " + num(x));
  return x;
}

double inRange(const json& v, const std::string& path, double lo, bool loOpen, double hi, bool hiOpen) {
  double x = number(v, path);
  bool ok = (loOpen ? x > lo : x >= lo) && (hiOpen ? x < hi : x <= hi);
  if (!ok)
    fail(path, num(x) + " is out of range " + (loOpen ? "(" : "[") + num(lo) + ", " + num(hi) +
                   (hiOpen ? ")" : "]"));
  return x;
}

double nonNegative(const json& v, const std::string& path) {
  double x = number(v, path);
  if (!(x >= 0)) fail(path, "must be >= 0, got " + num(x));
  return x;
}

// |v| without overflow for finite components up to DBL_MAX.
double stableNorm(const Vec3& v) {
  double m = v.cwiseAbs().maxCoeff();
  if (m == 0) return 0;
  return m * (v / m).norm();
}

Vec3 direction(const json& v, const std::string& path) {
  array(v, path);
  if (v.size() != 3) fail(path, "expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
  Vec3 d;
  for (int i = 0; i < 3; ++i) d[i] = number(v[i], at(path, i));
  if (!(stableNorm(d) > kMinDirectionNorm))
    fail(path, "zero-length direction (|d| must exceed " + num(kMinDirectionNorm) + ")");
  return d;
}

bool parallel(const Vec3& a, const Vec3& b) {
  // Normalise first so the cross product cannot overflow or underflow.
  Vec3 u = a / stableNorm(a), w = b / stableNorm(b);
  return u.cross(w).norm() <= kParallelSin;
}

int face(const json& v, const std::string& path, long faceCount) {
  long f = integer(v, path);
  if (f < 0) fail(path, std::to_string(f) + " is not a face (face ids start at 0)");
  if (faceCount >= 0 && f >= faceCount)
    fail(path, std::to_string(f) + " is not a face (mesh has " + std::to_string(faceCount) + ")");
  if (f > std::numeric_limits<int>::max()) fail(path, std::to_string(f) + " is not a face (too large)");
  return static_cast<int>(f);
}

const json* find(const json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}
const json& require(const json& obj, const std::string& path, const char* key) {
  const json* v = find(obj, key);
  if (!v) fail(join(path, key), "missing (required)");
  return *v;
}

// ---------------------------------------------------------------- sections

DesignParameters readParameters(const json& v, const std::string& path) {
  expectObject(v, path,
               {"lambda_star", "omega_c", "w_s", "w_d", "w_c", "w_perp", "w_a", "symmetry", "feature_angle_deg",
                "feature_min_length_rel", "target_quads", "quad_size"});
  DesignParameters p;
  if (auto* x = find(v, "lambda_star")) p.lambda_star = inRange(*x, join(path, "lambda_star"), 0, false, 1, false);
  if (auto* x = find(v, "omega_c")) p.omega_c = inRange(*x, join(path, "omega_c"), 0, false, 100, true);
  if (auto* x = find(v, "w_s")) p.w_s = nonNegative(*x, join(path, "w_s"));
  if (auto* x = find(v, "w_d")) p.w_d = nonNegative(*x, join(path, "w_d"));
  if (auto* x = find(v, "w_c")) p.w_c = nonNegative(*x, join(path, "w_c"));
  if (auto* x = find(v, "w_perp")) p.w_perp = nonNegative(*x, join(path, "w_perp"));
  if (auto* x = find(v, "w_a")) p.w_a = nonNegative(*x, join(path, "w_a"));
  if (auto* x = find(v, "symmetry")) {
    long n = integer(*x, join(path, "symmetry"));
    if (n < 1 || n > 12) fail(join(path, "symmetry"), std::to_string(n) + " is out of range [1, 12]");
    p.symmetry = static_cast<int>(n);
  }
  if (auto* x = find(v, "feature_angle_deg"))
    p.feature_angle_deg = inRange(*x, join(path, "feature_angle_deg"), 0, true, 180, true);
  if (auto* x = find(v, "feature_min_length_rel"))
    p.feature_min_length_rel = inRange(*x, join(path, "feature_min_length_rel"), 0, false, 1, false);
  if (auto* x = find(v, "target_quads")) {
    long n = integer(*x, join(path, "target_quads"));
    if (n <= 0) fail(join(path, "target_quads"), "must be > 0, got " + std::to_string(n));
    p.target_quads = n;
  }
  if (auto* x = find(v, "quad_size")) p.quad_size = positive(*x, join(path, "quad_size"), "quad size");
  if (p.target_quads && p.quad_size)
    fail(path, "target_quads and quad_size are both set (give one: a quad count or an edge length)");
  return p;
}

AutoConstraints readAuto(const json& v, const std::string& path) {
  expectObject(v, path,
               {"curvature", "curvature_ratio_max", "curvature_ratio_min", "curvature_radius_rel", "features", "boundary",
                "feature_sizing", "epsilon_rel", "s_min", "s_max"});
  AutoConstraints a;
  if (auto* x = find(v, "curvature")) a.curvature = boolean(*x, join(path, "curvature"));
  if (auto* x = find(v, "curvature_ratio_max")) {
    a.curvature_ratio_max = number(*x, join(path, "curvature_ratio_max"));
    if (!(a.curvature_ratio_max >= 1))
      fail(join(path, "curvature_ratio_max"), "must be >= 1, got " + num(a.curvature_ratio_max));
  }
  if (auto* x = find(v, "curvature_ratio_min")) {
    a.curvature_ratio_min = number(*x, join(path, "curvature_ratio_min"));
    if (!(a.curvature_ratio_min >= 1))
      fail(join(path, "curvature_ratio_min"), "must be >= 1, got " + num(a.curvature_ratio_min));
  }
  if (auto* x = find(v, "curvature_radius_rel"))
    a.curvature_radius_rel = inRange(*x, join(path, "curvature_radius_rel"), 0, false, 1, false);
  if (auto* x = find(v, "features")) a.features = boolean(*x, join(path, "features"));
  if (auto* x = find(v, "boundary")) a.boundary = boolean(*x, join(path, "boundary"));
  if (auto* x = find(v, "feature_sizing")) a.feature_sizing = boolean(*x, join(path, "feature_sizing"));
  if (auto* x = find(v, "epsilon_rel")) a.epsilon_rel = inRange(*x, join(path, "epsilon_rel"), 0, true, 1, true);
  if (auto* x = find(v, "s_min")) a.s_min = positive(*x, join(path, "s_min"), "size");
  if (auto* x = find(v, "s_max")) a.s_max = positive(*x, join(path, "s_max"), "size");
  if (a.s_min && a.s_max && *a.s_min > *a.s_max)
    fail(path, "s_min (" + num(*a.s_min) + ") is larger than s_max (" + num(*a.s_max) + ")");
  return a;
}

ScaleConstraint readScale(const json& v, const std::string& path, long faceCount) {
  expectObject(v, path, {"faces", "s"});
  ScaleConstraint c;
  const json& faces = array(require(v, path, "faces"), join(path, "faces"));
  if (faces.empty()) fail(join(path, "faces"), "empty (list at least one face)");
  for (std::size_t i = 0; i < faces.size(); ++i) c.faces.push_back(face(faces[i], at(join(path, "faces"), i), faceCount));
  c.s = positive(require(v, path, "s"), join(path, "s"), "scale s");
  return c;
}

DirectionPrimitive readDirection(const json& v, const std::string& path, long faceCount) {
  expectObject(v, path, {"face", "direction", "length"});
  DirectionPrimitive d;
  d.face = face(require(v, path, "face"), join(path, "face"), faceCount);
  d.direction = direction(require(v, path, "direction"), join(path, "direction"));
  if (auto* x = find(v, "length")) d.length = positive(*x, join(path, "length"), "length");
  return d;
}

AnglePrimitive readAngle(const json& v, const std::string& path, long faceCount) {
  expectObject(v, path, {"face", "d1", "d2"});
  AnglePrimitive a;
  a.face = face(require(v, path, "face"), join(path, "face"), faceCount);
  a.d1 = direction(require(v, path, "d1"), join(path, "d1"));
  a.d2 = direction(require(v, path, "d2"), join(path, "d2"));
  if (parallel(a.d1, a.d2)) fail(path, "d1 and d2 are parallel (an angle needs two independent directions)");
  return a;
}

FramePrimitive readFrame(const json& v, const std::string& path, long faceCount, int symmetry) {
  expectObject(v, path, {"face", "d1", "d2", "l1", "l2", "k"});
  FramePrimitive f;
  f.face = face(require(v, path, "face"), join(path, "face"), faceCount);
  f.d1 = direction(require(v, path, "d1"), join(path, "d1"));
  f.d2 = direction(require(v, path, "d2"), join(path, "d2"));
  if (parallel(f.d1, f.d2)) fail(path, "d1 and d2 are parallel (a frame needs two independent directions)");
  f.l1 = positive(require(v, path, "l1"), join(path, "l1"), "length");
  f.l2 = positive(require(v, path, "l2"), join(path, "l2"), "length");
  if (auto* x = find(v, "k")) {
    long k = integer(*x, join(path, "k"));
    if (k < 1 || k > 11) fail(join(path, "k"), std::to_string(k) + " is out of range [1, 11]");
    f.k = static_cast<int>(k);
  }
  // Eq. 10: the two vectors make the angle 2kπ/N in g; 0 or π (2k ≡ 0 mod N) is no frame.
  if ((2 * f.k) % symmetry == 0)
    fail(join(path, "k"), "k = " + std::to_string(f.k) + " with symmetry " + std::to_string(symmetry) +
                              " gives the angle 2k*pi/N = " + ((2 * f.k / symmetry) % 2 ? "pi" : "0") +
                              " between d1 and d2 (Eq. 10); choose k with 2k not a multiple of N" +
                              (symmetry <= 2 ? " (no k exists for symmetry 1 or 2: use directions)" : ""));
  return f;
}

CurvePrimitive readCurve(const json& v, const std::string& path, long faceCount) {
  expectObject(v, path, {"points", "rate", "length", "cut_smoothness"});
  CurvePrimitive c;
  const std::string pp = join(path, "points");
  const json& points = array(require(v, path, "points"), pp);
  if (points.size() < 2) fail(pp, "a curve needs at least 2 points, got " + std::to_string(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string p = at(pp, i);
    expectObject(points[i], p, {"face", "bary"});
    SurfacePoint sp;
    sp.face = face(require(points[i], p, "face"), join(p, "face"), faceCount);
    const std::string bp = join(p, "bary");
    const json& bary = array(require(points[i], p, "bary"), bp);
    if (bary.size() != 3) fail(bp, "expected 3 barycentric coordinates, got " + std::to_string(bary.size()));
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      sp.bary[k] = number(bary[k], at(bp, k));
      if (sp.bary[k] < -kBaryTolerance) fail(at(bp, k), "negative barycentric coordinate " + num(sp.bary[k]));
      sum += sp.bary[k];
    }
    if (std::fabs(sum - 1) > kBaryTolerance)
      fail(bp, "barycentric coordinates sum to " + num(sum) + ", not 1 (tolerance " + num(kBaryTolerance) + ")");
    if (!c.points.empty() && c.points.back().face == sp.face && c.points.back().bary == sp.bary)
      fail(p, "same point as " + at(pp, i - 1) + " (a curve segment must have length)");
    c.points.push_back(sp);
  }
  if (auto* x = find(v, "rate")) c.rate = number(*x, join(path, "rate"));
  if (auto* x = find(v, "length")) c.length = positive(*x, join(path, "length"), "length");
  if (auto* x = find(v, "cut_smoothness")) c.cut_smoothness = boolean(*x, join(path, "cut_smoothness"));
  return c;
}

// ---------------------------------------------------------------- cross-entry rules (schema/README.md)

void checkConflicts(const Design& d) {
  // A face's uniform scale is one number: the same face in two entries must agree.
  std::map<int, std::size_t> scaleOf;
  for (std::size_t i = 0; i < d.scales.size(); ++i)
    for (int f : d.scales[i].faces) {
      auto [it, fresh] = scaleOf.emplace(f, i);
      if (!fresh && it->second != i && d.scales[it->second].s != d.scales[i].s)
        fail("", at("scales", it->second) + " and " + at("scales", i) + " both set face " + std::to_string(f) +
                     " to different sizes (" + num(d.scales[it->second].s) + " vs " + num(d.scales[i].s) + ")");
    }
  // A frame fixes its face's metric completely (Eq. 5 / Eq. 10: three equations, three unknowns),
  // so that face takes no second frame and no scale, direction or angle.
  std::map<int, std::size_t> frameOf;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    auto [it, fresh] = frameOf.emplace(d.frames[i].face, i);
    if (!fresh)
      fail("", at("frames", it->second) + " and " + at("frames", i) + " both constrain face " +
                   std::to_string(d.frames[i].face) + " (a face takes at most one frame)");
  }
  auto frameConflict = [&](const std::string& what, int f) {
    auto it = frameOf.find(f);
    if (it != frameOf.end())
      fail("", what + " and " + at("frames", it->second) + " both constrain face " + std::to_string(f) +
                   ": a frame fixes the face's metric completely, remove one");
  };
  for (std::size_t i = 0; i < d.scales.size(); ++i)
    for (int f : d.scales[i].faces) frameConflict(at("scales", i), f);
  for (std::size_t i = 0; i < d.directions.size(); ++i) frameConflict(at("directions", i), d.directions[i].face);
  for (std::size_t i = 0; i < d.angles.size(); ++i) frameConflict(at("angles", i), d.angles[i].face);
  // One line on one face has one length: parallel directions on a face with different lengths.
  std::map<int, std::vector<std::size_t>> dirsOf;
  for (std::size_t i = 0; i < d.directions.size(); ++i) {
    const DirectionPrimitive& di = d.directions[i];
    auto& list = dirsOf[di.face];
    for (std::size_t j : list) {
      const DirectionPrimitive& dj = d.directions[j];
      if (dj.length && di.length && *dj.length != *di.length && parallel(dj.direction, di.direction))
        fail("", at("directions", j) + " and " + at("directions", i) + " give face " + std::to_string(di.face) +
                     " the same direction with different lengths (" + num(*dj.length) + " vs " + num(*di.length) + ")");
    }
    list.push_back(i);
  }
}

// ---------------------------------------------------------------- JSON text → DOM

// Walks nlohmann's parse events to know the JSON path of the value being read: refuses duplicate
// keys (nlohmann keeps the last silently) and nesting deeper than kMaxDepth, and names where a
// number overflowed.
class PathTracker {
 public:
  bool operator()(int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: push(false); break;
      case json::parse_event_t::array_start: push(true); break;
      case json::parse_event_t::key: {
        Frame& top = stack_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second)
          fail(path(), "duplicate key (each key may appear once; the earlier value would be ignored)");
        break;
      }
      case json::parse_event_t::value: advance(); break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack_.pop_back();
        advance();
        break;
    }
    return true;
  }
  // Path of the value currently being read.
  std::string path() const {
    std::string p;
    for (const Frame& f : stack_) p = f.isArray ? at(p, f.index) : join(p, sanitize(f.key));
    return p;
  }

 private:
  struct Frame {
    bool isArray = false;
    std::size_t index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  void push(bool isArray) {
    if (stack_.size() >= kMaxDepth) fail(path(), "nested deeper than " + std::to_string(kMaxDepth) + " levels");
    stack_.push_back(Frame{isArray, 0, {}, {}});
  }
  void advance() {
    if (!stack_.empty() && stack_.back().isArray) ++stack_.back().index;
  }
  std::vector<Frame> stack_;
};

std::string lineColumn(const std::string& text, std::size_t offset) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') ++line, col = 1;
    else ++col;
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

// nlohmann's message without its "[json.exception.x.y] " prefix, made printable.
std::string plainMessage(const std::exception& e) {
  std::string m = e.what();
  if (!m.empty() && m[0] == '[') {
    auto close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  return sanitize(m, 200);
}

Design readDesign(const json& root, long faceCount) {
  if (!root.is_object()) fail("", "expected a JSON object, got " + describe(root));
  const json* format = find(root, "format");
  if (!format) fail("format", "missing (a design file starts with \"format\": \"metricframe-design\")");
  if (!format->is_string() || format->get_ref<const std::string&>() != kFormat)
    fail("format", std::string("expected \"") + kFormat + "\", got " + describe(*format));
  const json* version = find(root, "version");
  if (!version) fail("version", "missing (this metricframe reads version 1)");
  long ver = integer(*version, "version");
  if (ver > kVersion)
    fail("version", "version " + std::to_string(ver) + " is newer than this metricframe reads (" +
                        std::to_string(kVersion) + ")");
  if (ver < kVersion)
    fail("version", std::to_string(ver) + " is not a metricframe-design version (this metricframe reads " +
                        std::to_string(kVersion) + ")");
  expectObject(root, "",
               {"$schema", "format", "version", "description", "parameters", "auto", "scales", "directions",
                "angles", "frames", "curves"});
  if (auto* x = find(root, "$schema"); x && !x->is_string()) fail("$schema", "expected a string, got " + describe(*x));
  if (auto* x = find(root, "description"); x && !x->is_string())
    fail("description", "expected a string, got " + describe(*x));

  Design d;
  if (auto* x = find(root, "parameters")) d.params = readParameters(*x, "parameters");
  if (auto* x = find(root, "auto")) d.autos = readAuto(*x, "auto");
  if (auto* x = find(root, "scales"))
    for (std::size_t i = 0; i < array(*x, "scales").size(); ++i) d.scales.push_back(readScale((*x)[i], at("scales", i), faceCount));
  if (auto* x = find(root, "directions"))
    for (std::size_t i = 0; i < array(*x, "directions").size(); ++i)
      d.directions.push_back(readDirection((*x)[i], at("directions", i), faceCount));
  if (auto* x = find(root, "angles"))
    for (std::size_t i = 0; i < array(*x, "angles").size(); ++i) d.angles.push_back(readAngle((*x)[i], at("angles", i), faceCount));
  if (auto* x = find(root, "frames"))
    for (std::size_t i = 0; i < array(*x, "frames").size(); ++i)
      d.frames.push_back(readFrame((*x)[i], at("frames", i), faceCount, d.params.symmetry));
  if (auto* x = find(root, "curves"))
    for (std::size_t i = 0; i < array(*x, "curves").size(); ++i) d.curves.push_back(readCurve((*x)[i], at("curves", i), faceCount));
  checkConflicts(d);
  return d;
}

json vec3Json(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }

}  // namespace

DesignResult parseDesign(const std::string& jsonText, long faceCount) {
  DesignResult result;
  PathTracker tracker;
  try {
    json root = json::parse(jsonText, std::ref(tracker), /*allow_exceptions=*/true, /*ignore_comments=*/false);
    result.design = readDesign(root, faceCount);
  } catch (const DesignError& e) {
    result.status = Status::invalid("design: " + e.message);
    result.design = Design{};
  } catch (const json::parse_error& e) {
    // nlohmann names line and column itself ("parse error at line 3, column 7: ...").
    result.status = Status::invalid("design: malformed JSON: " + plainMessage(e));
    result.design = Design{};
  } catch (const json::out_of_range& e) {
    // Number overflow ("1e999"): nlohmann gives the literal but not where; the tracker knows the path.
    std::string where = tracker.path();
    std::string m = plainMessage(e);
    auto q = m.find('\'');
    std::string lit = q == std::string::npos ? std::string() : m.substr(q + 1, m.rfind('\'') - q - 1);
    std::size_t off = lit.empty() ? std::string::npos : jsonText.find(lit);
    result.status = Status::invalid("design: " + (where.empty() ? std::string() : where + ": ") +
                                    "number " + sanitize(lit) + " overflows a double" +
                                    (off == std::string::npos ? "" : " (" + lineColumn(jsonText, off) + ")"));
    result.design = Design{};
  } catch (const std::exception& e) {
    result.status = Status::internal(std::string("design: unexpected error while reading: ") + sanitize(e.what(), 200));
    result.design = Design{};
  }
  return result;
}

std::string designToJson(const Design& d) {
  json root;
  root["format"] = kFormat;
  root["version"] = kVersion;
  json& p = root["parameters"];
  p["lambda_star"] = d.params.lambda_star;
  p["omega_c"] = d.params.omega_c;
  p["w_s"] = d.params.w_s;
  p["w_d"] = d.params.w_d;
  p["w_c"] = d.params.w_c;
  p["w_perp"] = d.params.w_perp;
  p["w_a"] = d.params.w_a;
  p["symmetry"] = d.params.symmetry;
  p["feature_angle_deg"] = d.params.feature_angle_deg;
  p["feature_min_length_rel"] = d.params.feature_min_length_rel;
  if (d.params.target_quads) p["target_quads"] = *d.params.target_quads;
  if (d.params.quad_size) p["quad_size"] = *d.params.quad_size;
  json& a = root["auto"];
  a["curvature"] = d.autos.curvature;
  a["curvature_ratio_max"] = d.autos.curvature_ratio_max;
  a["curvature_radius_rel"] = d.autos.curvature_radius_rel;
  a["curvature_ratio_min"] = d.autos.curvature_ratio_min;
  a["features"] = d.autos.features;
  a["boundary"] = d.autos.boundary;
  a["feature_sizing"] = d.autos.feature_sizing;
  a["epsilon_rel"] = d.autos.epsilon_rel;
  if (d.autos.s_min) a["s_min"] = *d.autos.s_min;
  if (d.autos.s_max) a["s_max"] = *d.autos.s_max;
  if (!d.scales.empty()) {
    json& s = root["scales"] = json::array();
    for (const auto& c : d.scales) s.push_back({{"faces", c.faces}, {"s", c.s}});
  }
  if (!d.directions.empty()) {
    json& s = root["directions"] = json::array();
    for (const auto& c : d.directions) {
      json e = {{"face", c.face}, {"direction", vec3Json(c.direction)}};
      if (c.length) e["length"] = *c.length;
      s.push_back(e);
    }
  }
  if (!d.angles.empty()) {
    json& s = root["angles"] = json::array();
    for (const auto& c : d.angles) s.push_back({{"face", c.face}, {"d1", vec3Json(c.d1)}, {"d2", vec3Json(c.d2)}});
  }
  if (!d.frames.empty()) {
    json& s = root["frames"] = json::array();
    for (const auto& c : d.frames)
      s.push_back({{"face", c.face}, {"d1", vec3Json(c.d1)}, {"d2", vec3Json(c.d2)}, {"l1", c.l1}, {"l2", c.l2}, {"k", c.k}});
  }
  if (!d.curves.empty()) {
    json& s = root["curves"] = json::array();
    for (const auto& c : d.curves) {
      json pts = json::array();
      for (const auto& sp : c.points) pts.push_back({{"face", sp.face}, {"bary", sp.bary}});
      json e = {{"points", pts}, {"cut_smoothness", c.cut_smoothness}};
      if (c.rate) e["rate"] = *c.rate;
      if (c.length) e["length"] = *c.length;
      s.push_back(e);
    }
  }
  // Non-finite numbers (only possible in a Design built in code) are written as null, which
  // parseDesign refuses: such a design does not round-trip, by design.
  return root.dump(2);
}

}  // namespace mf
