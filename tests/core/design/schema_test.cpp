// schema/design.schema.json and parseDesign accept the same language. The test walks the schema:
// for every object it names, a document holding that object with each of its properties (set to
// the schema's own example) must parse; a document with an extra key, or without a required key,
// must be refused naming that key; and every numeric bound the schema states (minimum, maximum,
// exclusive ones) must be where the parser draws the line.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/design/parse_design.h"

namespace mf {
namespace {

using json = nlohmann::json;

std::string projectDir() { return std::string(MF_EXAMPLES_DIR) + "/../.."; }

json loadSchema() {
  std::ifstream in(projectDir() + "/schema/design.schema.json");
  EXPECT_TRUE(in.good()) << "schema/design.schema.json not found";
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str());
}

class SchemaWalk {
 public:
  explicit SchemaWalk(json schema) : schema_(std::move(schema)) {}

  // `node` with a "$ref" into #/$defs replaced by the definition (sibling keywords win).
  json resolve(const json& node) const {
    if (!node.contains("$ref")) return node;
    std::string ref = node["$ref"].get<std::string>();
    const std::string prefix = "#/$defs/";
    EXPECT_EQ(ref.rfind(prefix, 0), 0u) << ref;
    json out = schema_["$defs"][ref.substr(prefix.size())];
    for (const auto& item : node.items())
      if (item.key() != "$ref") out[item.key()] = item.value();
    return out;
  }

  // A valid instance of `node`: its first example, or an object of its required properties.
  json sample(const json& raw) const {
    json node = resolve(raw);
    if (node.contains("examples")) return node["examples"][0];
    if (node.contains("const")) return node["const"];
    std::string type = node.value("type", "");
    if (type == "object") {
      json o = json::object();
      for (const auto& r : node.value("required", json::array())) {
        std::string k = r.get<std::string>();
        o[k] = sample(node["properties"][k]);
      }
      return o;
    }
    if (type == "array") return json::array({sample(node["items"])});
    ADD_FAILURE() << "no example for schema node " << node.dump();
    return nullptr;
  }

  using Embed = std::function<json(const json&)>;  // places an object's value into a whole design

  // Calls `visitObject(objectNode, embed, path)` for every object schema reachable from the root.
  void walk(const std::function<void(const json&, const Embed&, const std::string&)>& visitObject) const {
    walkNode(schema_, [](const json& v) { return v; }, "", visitObject);
  }

 private:
  void walkNode(const json& raw, const Embed& embed, const std::string& path,
                const std::function<void(const json&, const Embed&, const std::string&)>& visit) const {
    json node = resolve(raw);
    if (node.value("type", "") != "object" || !node.contains("properties")) return;
    visit(node, embed, path);
    for (const auto& item : node["properties"].items()) {
      const std::string key = item.key();  // a named copy: lambdas below capture it
      json child = resolve(item.value());
      std::string childPath = path.empty() ? key : path + "." + key;
      json base = sample(node);
      if (child.value("type", "") == "object") {
        walkNode(child, [=](const json& v) { json o = base; o[key] = v; return embed(o); }, childPath, visit);
      } else if (child.value("type", "") == "array") {
        json items = resolve(child["items"]);
        json arr = sample(child);
        walkNode(items, [=](const json& v) { json o = base, a = arr; a[0] = v; o[key] = a; return embed(o); },
                 childPath + "[0]", visit);
      }
    }
  }
  json schema_;
};

TEST(DesignSchema, IsDraft202012AndClosed) {
  json s = loadSchema();
  EXPECT_EQ(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
  // Every object schema forbids unknown keys, as the parser does.
  int objects = 0;
  SchemaWalk(s).walk([&](const json& node, const SchemaWalk::Embed&, const std::string& path) {
    ++objects;
    EXPECT_EQ(node.value("additionalProperties", true), false) << path;
  });
  EXPECT_GE(objects, 8);  // root, parameters, auto, scales, directions, angles, frames, curves, points
}

TEST(DesignSchema, EveryKeyTheSchemaNamesIsAccepted) {
  SchemaWalk walk(loadSchema());
  int keys = 0;
  walk.walk([&](const json& node, const SchemaWalk::Embed& embed, const std::string& path) {
    json base = walk.sample(node);
    ASSERT_TRUE(parseDesign(embed(base).dump()).status.ok()) << path << ": " << embed(base).dump();
    for (const auto& item : node["properties"].items()) {
      const std::string key = item.key();
      json o = base;
      o[key] = walk.sample(item.value());
      DesignResult r = parseDesign(embed(o).dump());
      EXPECT_TRUE(r.status.ok()) << path << "." << key << ": " << r.status.message;
      ++keys;
    }
  });
  EXPECT_GE(keys, 45);
}

TEST(DesignSchema, KeysTheSchemaDoesNotNameAreRefused) {
  SchemaWalk walk(loadSchema());
  walk.walk([&](const json& node, const SchemaWalk::Embed& embed, const std::string& path) {
    json o = walk.sample(node);
    o["not_in_the_schema"] = 1;
    DesignResult r = parseDesign(embed(o).dump());
    ASSERT_FALSE(r.status.ok()) << path;
    EXPECT_NE(r.status.message.find("not_in_the_schema: unknown key"), std::string::npos) << r.status.message;
    // The parser lists the keys it knows there: exactly the schema's properties, both ways.
    const std::string marker = "(known keys: ";
    auto at = r.status.message.find(marker);
    ASSERT_NE(at, std::string::npos) << r.status.message;
    std::istringstream known(r.status.message.substr(at + marker.size()));
    std::set<std::string> parserKeys, schemaKeys;
    for (std::string k; known >> k;) parserKeys.insert(k.back() == ')' ? k.substr(0, k.size() - 1) : k);
    for (const auto& item : node["properties"].items()) schemaKeys.insert(item.key());
    EXPECT_EQ(parserKeys, schemaKeys) << path;
  });
}

TEST(DesignSchema, RequiredKeysAreRequired) {
  SchemaWalk walk(loadSchema());
  int required = 0;
  walk.walk([&](const json& node, const SchemaWalk::Embed& embed, const std::string& path) {
    for (const auto& r : node.value("required", json::array())) {
      json o = walk.sample(node);
      std::string key = r.get<std::string>();
      o.erase(key);
      DesignResult res = parseDesign(embed(o).dump());
      ASSERT_FALSE(res.status.ok()) << path << " without " << key;
      EXPECT_NE(res.status.message.find(key + ": missing"), std::string::npos) << res.status.message;
      ++required;
    }
  });
  EXPECT_GE(required, 14);
}

TEST(DesignSchema, NumericBoundsMatchTheParser) {
  SchemaWalk walk(loadSchema());
  int bounds = 0;
  walk.walk([&](const json& node, const SchemaWalk::Embed& embed, const std::string& path) {
    for (const auto& item : node["properties"].items()) {
      const std::string key = item.key();  // structured bindings cannot be captured in C++17 (clang)
      json child = walk.resolve(item.value());
      std::string type = child.value("type", "");
      if (type != "number" && type != "integer") continue;
      auto parses = [&](const json& value) {
        json o = walk.sample(node);
        o[key] = value;
        return parseDesign(embed(o).dump()).status.ok();
      };
      // Just beyond a bound: the next integer, or a relative step of 1e-9 (far above rounding,
      // far below any meaningful value).
      auto beyond = [&](double b, int sign) -> json {
        if (type == "integer") return json(static_cast<std::int64_t>(b) + sign);
        return json(b + sign * std::max(1e-9, 1e-9 * std::fabs(b)));
      };
      std::string where = path + "." + key;
      if (child.contains("minimum")) {
        EXPECT_TRUE(parses(child["minimum"])) << where << " at minimum";
        EXPECT_FALSE(parses(beyond(child["minimum"].get<double>(), -1))) << where << " below minimum";
        ++bounds;
      }
      if (child.contains("maximum")) {
        EXPECT_TRUE(parses(child["maximum"])) << where << " at maximum";
        EXPECT_FALSE(parses(beyond(child["maximum"].get<double>(), +1))) << where << " above maximum";
        ++bounds;
      }
      if (child.contains("exclusiveMinimum")) {
        double b = child["exclusiveMinimum"].get<double>();
        EXPECT_FALSE(parses(b)) << where << " at exclusive minimum";
        EXPECT_TRUE(parses(beyond(b, +1))) << where << " just above exclusive minimum";
        ++bounds;
      }
      if (child.contains("exclusiveMaximum")) {
        double b = child["exclusiveMaximum"].get<double>();
        EXPECT_FALSE(parses(b)) << where << " at exclusive maximum";
        EXPECT_TRUE(parses(beyond(b, -1))) << where << " just below exclusive maximum";
        ++bounds;
      }
      // Wrong type and non-finite spellings are refused for every numeric field.
      EXPECT_FALSE(parses("1")) << where << " as a string";
      EXPECT_FALSE(parses("NaN")) << where << " as \"NaN\"";
      EXPECT_FALSE(parses(nullptr)) << where << " as null";
      if (type == "integer") EXPECT_FALSE(parses(child.contains("minimum") ? child["minimum"].get<double>() + 0.5 : 0.5)) << where;
    }
  });
  EXPECT_GE(bounds, 25);
}

}  // namespace
}  // namespace mf
