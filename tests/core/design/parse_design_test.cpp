// parseDesign: the catalogue of bad design files, each refused with a message naming the field,
// and designToJson's round trip. Messages are matched by fragment, so wording may evolve while the
// path and the reason stay.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/design/parse_design.h"

namespace mf {
namespace {

// A version-1 design with `body` (JSON members, without braces) after the header.
std::string doc(const std::string& body) {
  std::string s = R"({"format": "metricframe-design", "version": 1)";
  if (!body.empty()) s += ", " + body;
  return s + "}";
}

struct BadCase {
  const char* name;
  std::string text;
  long faceCount;
  std::string fragment;  // must occur in the Status message
};

class BadDesign : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadDesign, RefusedWithMessageNamingTheField) {
  const BadCase& c = GetParam();
  DesignResult r = parseDesign(c.text, c.faceCount);
  ASSERT_FALSE(r.status.ok()) << c.text;
  EXPECT_EQ(r.status.code, StatusCode::InvalidInput);
  EXPECT_NE(r.status.message.find(c.fragment), std::string::npos)
      << "message: " << r.status.message << "\nexpected fragment: " << c.fragment;
  // One line, printable: it goes to a terminal, a JS Error and a report.
  for (char ch : r.status.message) EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << r.status.message;
  // A refused design is the empty default one, never half-read.
  EXPECT_TRUE(r.design == Design{});
}

const std::string kDir = R"("direction": [1, 0, 0])";

INSTANTIATE_TEST_SUITE_P(
    Catalogue, BadDesign,
    ::testing::Values(
        // --- the envelope
        BadCase{"malformed", "{\"format\": \"metricframe-design\",\n \"version\": 1,,}", -1, "line 2, column"},
        BadCase{"empty_text", "", -1, "malformed JSON"},
        BadCase{"not_object", "[1, 2]", -1, "design: expected a JSON object"},
        BadCase{"missing_format", R"({"version": 1})", -1, "format: missing"},
        BadCase{"wrong_format", R"({"format": "metricframe-field", "version": 1})", -1,
                "format: expected \"metricframe-design\""},
        BadCase{"missing_version", R"({"format": "metricframe-design"})", -1, "version: missing"},
        BadCase{"newer_version", R"({"format": "metricframe-design", "version": 2})", -1,
                "version 2 is newer than this metricframe reads (1)"},
        BadCase{"version_zero", R"({"format": "metricframe-design", "version": 0})", -1,
                "not a metricframe-design version"},
        BadCase{"version_string", R"({"format": "metricframe-design", "version": "1"})", -1,
                "version: expected a number"},
        BadCase{"unknown_top", doc(R"("direction": [])"), -1, "direction: unknown key (did you mean directions?)"},
        BadCase{"unknown_far", doc(R"("zzzzzzzz": 1)"), -1, "zzzzzzzz: unknown key (known keys:"},
        BadCase{"duplicate_key", doc(R"("parameters": {"w_s": 1, "w_s": 2})"), -1, "parameters.w_s: duplicate key"},
        BadCase{"too_deep", doc(R"("description": )" + std::string(100, '[') + std::string(100, ']')), -1,
                "nested deeper than"},
        BadCase{"bad_utf8", doc("\"description\": \"\xff\xfe\""), -1, "malformed JSON"},
        BadCase{"description_number", doc(R"("description": 3)"), -1, "description: expected a string"},
        // --- parameters
        BadCase{"unknown_param", doc(R"("parameters": {"lamda_star": 0.5})"), -1,
                "parameters.lamda_star: unknown key (did you mean lambda_star?)"},
        BadCase{"params_not_object", doc(R"("parameters": [])"), -1, "parameters: expected an object"},
        BadCase{"lambda_high", doc(R"("parameters": {"lambda_star": 1.5})"), -1, "parameters.lambda_star: 1.5 is out of range [0, 1]"},
        BadCase{"lambda_negative", doc(R"("parameters": {"lambda_star": -0.1})"), -1, "parameters.lambda_star"},
        BadCase{"lambda_nan_string", doc(R"("parameters": {"lambda_star": "NaN"})"), -1,
                "parameters.lambda_star: non-finite value \"NaN\""},
        BadCase{"inf_string", doc(R"("parameters": {"w_s": "-Infinity"})"), -1, "parameters.w_s: non-finite"},
        BadCase{"overflow", doc("\"parameters\": {\n  \"w_d\": 1e999}"), -1,
                "parameters.w_d: number 1e999 overflows a double (line 2, column 10)"},
        BadCase{"overflow_in_array", doc(R"("directions": [{"face": 0, "direction": [1, -1e400, 0]}])"), -1,
                "directions[0].direction[1]: number -1e400 overflows"},
        BadCase{"omega_100", doc(R"("parameters": {"omega_c": 100})"), -1, "parameters.omega_c: 100 is out of range [0, 100)"},
        BadCase{"weight_negative", doc(R"("parameters": {"w_c": -1})"), -1, "parameters.w_c: must be >= 0"},
        BadCase{"orthogonality_weight_negative", doc(R"("parameters": {"w_perp": -0.5})"), -1, "parameters.w_perp: must be >= 0"},
        BadCase{"weight_bool", doc(R"("parameters": {"w_a": true})"), -1, "parameters.w_a: expected a number, got true"},
        BadCase{"symmetry_0", doc(R"("parameters": {"symmetry": 0})"), -1, "parameters.symmetry: 0 is out of range [1, 12]"},
        BadCase{"symmetry_13", doc(R"("parameters": {"symmetry": 13})"), -1, "parameters.symmetry: 13 is out of range"},
        BadCase{"symmetry_frac", doc(R"("parameters": {"symmetry": 4.5})"), -1, "parameters.symmetry: expected an integer"},
        BadCase{"target_quads_0", doc(R"("parameters": {"target_quads": 0})"), -1, "parameters.target_quads: must be > 0"},
        BadCase{"quad_size_neg", doc(R"("parameters": {"quad_size": -2})"), -1, "parameters.quad_size: quad size must be > 0"},
        BadCase{"both_densities", doc(R"("parameters": {"quad_size": 2, "target_quads": 100})"), -1,
                "target_quads and quad_size are both set"},
        BadCase{"feature_angle_0", doc(R"("parameters": {"feature_angle_deg": 0})"), -1,
                "parameters.feature_angle_deg: 0 is out of range (0, 180)"},
        BadCase{"feature_angle_180", doc(R"("parameters": {"feature_angle_deg": 180})"), -1, "feature_angle_deg"},
        // --- auto
        BadCase{"auto_unknown", doc(R"("auto": {"feature": true})"), -1, "auto.feature: unknown key (did you mean features?)"},
        BadCase{"auto_not_bool", doc(R"("auto": {"boundary": 1})"), -1, "auto.boundary: expected true or false"},
        BadCase{"auto_ratio", doc(R"("auto": {"curvature_ratio_max": 0.5})"), -1, "auto.curvature_ratio_max: must be >= 1"},
        BadCase{"auto_eps", doc(R"("auto": {"epsilon_rel": 0})"), -1, "auto.epsilon_rel: 0 is out of range (0, 1)"},
        BadCase{"auto_smin_smax", doc(R"("auto": {"s_min": 2, "s_max": 1})"), -1, "auto: s_min (2) is larger than s_max (1)"},
        BadCase{"auto_smin_zero", doc(R"("auto": {"s_min": 0})"), -1, "auto.s_min: size must be > 0"},
        // --- scales
        BadCase{"scale_zero", doc(R"("scales": [{"faces": [1], "s": 0}])"), -1, "scales[0].s: scale s must be > 0, got 0"},
        BadCase{"scale_negative", doc(R"("scales": [{"faces": [1], "s": -3}])"), -1, "scales[0].s"},
        BadCase{"scale_missing_s", doc(R"("scales": [{"faces": [1]}])"), -1, "scales[0].s: missing (required)"},
        BadCase{"scale_empty_faces", doc(R"("scales": [{"faces": [], "s": 1}])"), -1, "scales[0].faces: empty"},
        BadCase{"scale_face_range", doc(R"("scales": [{"faces": [0, 48], "s": 1}])"), 48,
                "scales[0].faces[1]: 48 is not a face (mesh has 48)"},
        BadCase{"scale_face_negative", doc(R"("scales": [{"faces": [-1], "s": 1}])"), -1, "scales[0].faces[0]: -1 is not a face"},
        BadCase{"scale_face_float", doc(R"("scales": [{"faces": [1.5], "s": 1}])"), -1, "scales[0].faces[0]: expected an integer"},
        BadCase{"scale_face_huge", doc(R"("scales": [{"faces": [99999999999999999999], "s": 1}])"), -1,
                "scales[0].faces[0]: 1e+20 is out of the integer range"},
        BadCase{"scale_conflict", doc(R"("scales": [{"faces": [3, 17], "s": 1}, {"faces": [4], "s": 2}, {"faces": [17], "s": 3}])"), -1,
                "scales[0] and scales[2] both set face 17 to different sizes (1 vs 3)"},
        BadCase{"scales_not_array", doc(R"("scales": {"faces": [1], "s": 1})"), -1, "scales: expected an array"},
        // --- directions
        BadCase{"dir_face_range", doc(R"("directions": [{"face": 0, )" + kDir + R"(}, {"face": 90210, )" + kDir + "}]"), 5856,
                "directions[1].face: 90210 is not a face (mesh has 5856)"},
        BadCase{"dir_zero", doc(R"("directions": [{"face": 0, "direction": [0, 0, 0]}])"), -1,
                "directions[0].direction: zero-length direction"},
        BadCase{"dir_two_numbers", doc(R"("directions": [{"face": 0, "direction": [1, 0]}])"), -1,
                "directions[0].direction: expected 3 numbers"},
        BadCase{"dir_string_component", doc(R"("directions": [{"face": 0, "direction": [1, "nan", 0]}])"), -1,
                "directions[0].direction[1]: non-finite value"},
        BadCase{"dir_length_zero", doc(R"("directions": [{"face": 0, )" + kDir + R"(, "length": 0}])"), -1,
                "directions[0].length: length must be > 0"},
        BadCase{"dir_unknown", doc(R"("directions": [{"face": 0, )" + kDir + R"(, "lenght": 1}])"), -1,
                "directions[0].lenght: unknown key (did you mean length?)"},
        BadCase{"dir_missing_face", doc(R"("directions": [{)" + kDir + "}]"), -1, "directions[0].face: missing"},
        BadCase{"dir_same_line_lengths", doc(R"("directions": [{"face": 5, "direction": [1, 1, 0], "length": 1}, {"face": 5, "direction": [-2, -2, 0], "length": 2}])"), -1,
                "directions[0] and directions[1] give face 5 the same direction with different lengths (1 vs 2)"},
        // --- angles
        BadCase{"angle_parallel", doc(R"("angles": [{"face": 2, "d1": [1, 0, 0], "d2": [-3, 0, 0]}])"), -1,
                "angles[0]: d1 and d2 are parallel"},
        BadCase{"angle_zero_d2", doc(R"("angles": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 0, 0]}])"), -1, "angles[0].d2: zero-length"},
        // --- frames
        BadCase{"frame_parallel", doc(R"("frames": [{"face": 2, "d1": [1, 2, 3], "d2": [2, 4, 6], "l1": 1, "l2": 1}])"), -1,
                "frames[0]: d1 and d2 are parallel"},
        BadCase{"frame_l2_zero", doc(R"("frames": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 0}])"), -1,
                "frames[0].l2: length must be > 0"},
        BadCase{"frame_missing_l1", doc(R"("frames": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l2": 1}])"), -1,
                "frames[0].l1: missing"},
        BadCase{"frame_k_degenerate", doc(R"("frames": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 1, "k": 2}])"), -1,
                "frames[0].k: k = 2 with symmetry 4 gives the angle 2k*pi/N = pi"},
        BadCase{"frame_symmetry_2", doc(R"("parameters": {"symmetry": 2}, "frames": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 1}])"), -1,
                "no k exists for symmetry 1 or 2"},
        BadCase{"two_frames", doc(R"("frames": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 1}, {"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 2}])"), -1,
                "frames[0] and frames[1] both constrain face 2 (a face takes at most one frame)"},
        BadCase{"frame_and_direction", doc(R"("directions": [{"face": 2, )" + kDir + R"(}], "frames": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 1}])"), -1,
                "directions[0] and frames[0] both constrain face 2: a frame fixes the face's metric completely"},
        BadCase{"frame_and_scale", doc(R"("scales": [{"faces": [7, 2], "s": 1}], "frames": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 1}])"), -1,
                "scales[0] and frames[0] both constrain face 2"},
        BadCase{"frame_and_angle", doc(R"("angles": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0]}], "frames": [{"face": 2, "d1": [1, 0, 0], "d2": [0, 1, 0], "l1": 1, "l2": 1}])"), -1,
                "angles[0] and frames[0] both constrain face 2"},
        // --- curves
        BadCase{"curve_one_point", doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0, 0]}]}])"), -1,
                "curves[0].points: a curve needs at least 2 points, got 1"},
        BadCase{"curve_bary_negative", doc(R"("curves": [{"points": [{"face": 0, "bary": [1.5, -0.5, 0]}, {"face": 1, "bary": [0, 1, 0]}]}])"), -1,
                "curves[0].points[0].bary[1]: negative barycentric coordinate -0.5"},
        BadCase{"curve_bary_sum", doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0, 0]}, {"face": 1, "bary": [0.5, 0.5, 0.1]}]}])"), -1,
                "curves[0].points[1].bary: barycentric coordinates sum to 1.1, not 1"},
        BadCase{"curve_bary_two", doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0]}, {"face": 1, "bary": [0, 1, 0]}]}])"), -1,
                "curves[0].points[0].bary: expected 3 barycentric coordinates"},
        BadCase{"curve_face_range", doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0, 0]}, {"face": 500, "bary": [0, 1, 0]}]}])"), 500,
                "curves[0].points[1].face: 500 is not a face (mesh has 500)"},
        BadCase{"curve_repeated_point", doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0, 0]}, {"face": 0, "bary": [1, 0, 0]}]}])"), -1,
                "curves[0].points[1]: same point as curves[0].points[0]"},
        BadCase{"curve_length_neg", doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0, 0]}, {"face": 1, "bary": [0, 1, 0]}], "length": -1}])"), -1,
                "curves[0].length: length must be > 0"},
        BadCase{"curve_rate_string", doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0, 0]}, {"face": 1, "bary": [0, 1, 0]}], "rate": "inf"}])"), -1,
                "curves[0].rate: non-finite value"},
        BadCase{"curve_cut_not_bool", doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0, 0]}, {"face": 1, "bary": [0, 1, 0]}], "cut_smoothness": "yes"}])"), -1,
                "curves[0].cut_smoothness: expected true or false, got the string \"yes\""}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(ParseDesign, MinimalDesignGivesPaperDefaults) {
  DesignResult r = parseDesign(doc(""));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.design == Design{});
  EXPECT_EQ(r.design.params.lambda_star, 0.95);
  EXPECT_EQ(r.design.params.w_s, 0.01);
  EXPECT_EQ(r.design.params.w_d, 0.01);
  EXPECT_EQ(r.design.params.w_c, 0.01);
  EXPECT_EQ(r.design.params.w_perp, 0);  // not in the paper's E_Ac: off
  EXPECT_EQ(r.design.params.omega_c, 0);
}

TEST(ParseDesign, AcceptsBoundaryValuesOfRanges) {
  // Closed ends of the documented ranges are accepted, open ends refused by the catalogue above.
  DesignResult r = parseDesign(doc(
      R"("parameters": {"lambda_star": 0, "omega_c": 0, "w_s": 0, "symmetry": 12, "feature_angle_deg": 179.9},)"
      R"("auto": {"curvature_ratio_max": 1, "s_min": 1, "s_max": 1})"));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  r = parseDesign(doc(R"("parameters": {"lambda_star": 1, "omega_c": 99.99, "symmetry": 1})"));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
}

TEST(ParseDesign, BarycentricToleranceIs1em6) {
  auto curve = [](const std::string& b) {
    return doc(R"("curves": [{"points": [{"face": 0, "bary": [1, 0, 0]}, {"face": 1, "bary": )" + b + "}]}]");
  };
  EXPECT_TRUE(parseDesign(curve("[0.5, 0.5, 5e-7]")).status.ok());
  EXPECT_TRUE(parseDesign(curve("[0.5000005, 0.5, -5e-7]")).status.ok());
  EXPECT_FALSE(parseDesign(curve("[0.5, 0.5, 2e-6]")).status.ok());
  EXPECT_FALSE(parseDesign(curve("[0.5, 0.500003, -2e-6]")).status.ok());
}

TEST(ParseDesign, ConsistentRepeatsAreAccepted) {
  // The same face in two scale entries with the same s, and parallel directions without lengths,
  // say the same thing twice: accepted.
  DesignResult r = parseDesign(doc(
      R"("scales": [{"faces": [1, 2], "s": 2}, {"faces": [2, 3], "s": 2}],)"
      R"("directions": [{"face": 4, "direction": [1, 0, 0]}, {"face": 4, "direction": [2, 0, 0]}])"));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.design.scales.size(), 2u);
  EXPECT_EQ(r.design.directions.size(), 2u);
}

TEST(ParseDesign, FaceIdsUncheckedWithoutMesh) {
  std::string t = doc(R"("directions": [{"face": 90210, "direction": [0, 0, 1]}])");
  EXPECT_TRUE(parseDesign(t).status.ok());
  EXPECT_FALSE(parseDesign(t, 5856).status.ok());
  EXPECT_TRUE(parseDesign(t, 90211).status.ok());
}

TEST(ParseDesign, IntegralFloatIsAnInteger) {
  // JSON Schema's "integer" accepts 4.0; so does the parser.
  DesignResult r = parseDesign(doc(R"("parameters": {"symmetry": 6.0})"));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.design.params.symmetry, 6);
}

TEST(ParseDesign, HugeComponentsDoNotOverflowTheNormChecks) {
  // |d|² overflows for components near DBL_MAX; the checks normalise first.
  DesignResult r = parseDesign(doc(R"("angles": [{"face": 0, "d1": [1e308, 1e308, 0], "d2": [0, 1e-6, 1e-300]}])"));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
}

Design richDesign() {
  Design d;
  d.params.lambda_star = 0.4;
  d.params.omega_c = 3;
  d.params.w_s = 0.1 + 0.2;  // not a short decimal: the writer must keep every bit
  d.params.w_a = 1.0 / 3.0;
  d.params.w_perp = 0.02;
  d.params.symmetry = 6;
  d.params.feature_angle_deg = 30;
  d.params.target_quads = 1234;
  d.autos.curvature = true;
  d.autos.features = true;
  d.autos.boundary = true;
  d.autos.feature_sizing = true;
  d.autos.curvature_ratio_max = 7.5;
  d.autos.epsilon_rel = 2e-4;
  d.autos.s_min = 1e-3;
  d.autos.s_max = std::nextafter(2.0, 3.0);
  d.scales.push_back({{0, 1, 2}, 0.5});
  d.scales.push_back({{10}, 3});
  d.directions.push_back({3, Vec3(1, 2, 3), std::nullopt});
  d.directions.push_back({4, Vec3(-0.1, 0, 1e-9), 2.5});
  d.angles.push_back({5, Vec3(1, 0, 0), Vec3(0.3, 1, 0)});
  FramePrimitive f;
  f.face = 6;
  f.d1 = Vec3(1, 0, 0);
  f.d2 = Vec3(0.5, 0.8660254037844386, 0);
  f.l1 = 1;
  f.l2 = 2;
  f.k = 1;
  d.frames.push_back(f);
  CurvePrimitive c;
  c.points = {{7, {0.2, 0.3, 0.5}}, {8, {1.0 / 3, 1.0 / 3, 1.0 / 3}}, {9, {0, 0, 1}}};
  c.rate = -0.25;
  c.length = 0.75;
  c.cut_smoothness = true;
  d.curves.push_back(c);
  d.curves.push_back({{{1, {1, 0, 0}}, {2, {0, 1, 0}}}, std::nullopt, std::nullopt, false});
  return d;
}

TEST(DesignToJson, RoundTripsExactly) {
  for (const Design& d : {Design{}, richDesign()}) {
    std::string text = designToJson(d);
    DesignResult r = parseDesign(text, 11);
    ASSERT_TRUE(r.status.ok()) << r.status.message << "\n" << text;
    EXPECT_TRUE(r.design == d) << text;
    // Idempotent: writing what was read gives the same text.
    EXPECT_EQ(designToJson(r.design), text);
  }
  Design q = richDesign();
  q.params.target_quads.reset();
  q.params.quad_size = 0.05;
  DesignResult r = parseDesign(designToJson(q));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(r.design == q);
  EXPECT_FALSE(r.design == richDesign());  // the comparison can fail
}

TEST(DesignToJson, NonFiniteDesignIsRefusedOnReading) {
  Design d;
  d.params.w_s = std::numeric_limits<double>::quiet_NaN();
  DesignResult r = parseDesign(designToJson(d));
  ASSERT_FALSE(r.status.ok());
  EXPECT_NE(r.status.message.find("parameters.w_s"), std::string::npos) << r.status.message;
}

}  // namespace
}  // namespace mf
