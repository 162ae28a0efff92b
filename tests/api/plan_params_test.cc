// The plan parameters' table: the served OpenAPI document states exactly the bounds and defaults
// the decoder applies (each bound decoded from both sides), the mission form lists every key a
// mission's params carry, the robot's own rules point at members structurally, and docs/api.md
// holds the generated table.
#include "api/plan_params.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>

#include "api/codec.h"
#include "api/service.h"

namespace furrow::api {
namespace {

using json = nlohmann::json;

json ServedSchemas() {
  // A service's document needs no store (as `furrowd openapi` prints it).
  const std::unique_ptr<Service> service = NewService(ServiceOptions{});
  return json::parse(service->OpenApiDocument())["components"]["schemas"];
}

// A request setting `member` (a top-level key, or "robot/<member>") to `value`, with the other
// speed keeping the robot's rule cruise <= max true at every bound, and the wheelbase the rule
// wheelbase <= length of a car's box.
json RequestWith(const std::string& member, const json& value) {
  json request = json::object();
  const std::string robot_prefix = "robot/";
  if (member.rfind(robot_prefix, 0) == 0) {
    const std::string name = member.substr(robot_prefix.size());
    request["robot"][name] = value;
    if (name == "max_speed_mps")
      request["robot"]["cruise_speed_mps"] = RobotParams::kSpeedRangeMps.min;
    if (name == "cruise_speed_mps")
      request["robot"]["max_speed_mps"] = RobotParams::kSpeedRangeMps.max;
    if (name == "length_m") request["robot"]["wheelbase_m"] = value;
  } else {
    request[member] = value;
    if (member == "cruise_speed_mps")
      request["robot"]["max_speed_mps"] = RobotParams::kSpeedRangeMps.max;
  }
  return request;
}

// The value next to `bound` (a schema's minimum or maximum), away from the allowed side
// (`outward`) or into it: the next integer, or the next double.
json Next(const json& schema, const json& bound, bool below, bool outward) {
  const bool down = below == outward;
  if (schema["type"] == "integer") {
    const std::int64_t value = bound.get<std::int64_t>();
    if (!down && value == INT64_MAX) return static_cast<std::uint64_t>(value) + 1;
    return down ? value - 1 : value + 1;
  }
  return std::nextafter(bound.get<double>(), down ? -INFINITY : INFINITY);
}

void ExpectAccepted(const std::string& member, const json& value) {
  const json request = RequestWith(member, value);
  ApiResult<PlanParams> decoded = PlanParamsFromJson(request);
  EXPECT_TRUE(decoded.ok()) << request.dump() << ": " << decoded.error().ToString();
}

void ExpectRefused(const std::string& member, const json& value) {
  const json request = RequestWith(member, value);
  ApiResult<PlanParams> decoded = PlanParamsFromJson(request);
  ASSERT_FALSE(decoded.ok()) << request.dump();
  EXPECT_EQ(decoded.error().pointer, "/" + member) << decoded.error().ToString();
}

// Each bound of the schema of `member`: an inclusive one decodes and the next value past it does
// not; an exclusive one does not decode and the next value inside does.
int CheckBounds(const std::string& member, const json& schema) {
  int checked = 0;
  for (const auto& [keyword, below, exclusive] :
       {std::tuple{"minimum", true, false}, std::tuple{"exclusiveMinimum", true, true},
        std::tuple{"maximum", false, false}, std::tuple{"exclusiveMaximum", false, true}}) {
    if (!schema.contains(keyword)) continue;
    const json& at = schema[keyword];
    SCOPED_TRACE(member + " " + keyword + " " + at.dump());
    if (exclusive) {
      ExpectRefused(member, at);
      ExpectAccepted(member, Next(schema, at, below, false));
    } else {
      ExpectAccepted(member, at);
      ExpectRefused(member, Next(schema, at, below, true));
    }
    ++checked;
  }
  return checked;
}

TEST(PlanParamsTable, TheDocumentsBoundsAreTheDecodersFromBothSides) {
  const json request = ServedSchemas()["MissionRequest"];
  int checked = 0;
  for (const auto& [name, schema] : request["properties"].items()) {
    if (name == "field_id" || name == "name") continue;  // the handler's, not plan parameters
    if (name == "robot") {
      for (const auto& [member, member_schema] : schema["properties"].items()) {
        checked += CheckBounds("robot/" + member, member_schema);
      }
    } else {
      checked += CheckBounds(name, schema);
    }
  }
  // Lengths and speeds of the robot and its shorthands, the sample step, the GA's and the seed.
  EXPECT_GE(checked, 25);
  // The GA's bounds are the planner's: 2 parents at least, 0 generations allowed.
  EXPECT_EQ(request["properties"]["ga_population"]["minimum"], 2);
  EXPECT_EQ(request["properties"]["ga_generations"]["minimum"], 0);
}

TEST(PlanParamsTable, TheDocumentsDefaultsAreTheDecodersAndUnknownMembersAreRefused) {
  const json request = ServedSchemas()["MissionRequest"];
  const json decoded = PlanParamsToJson(*PlanParamsFromJson(json::object()));
  for (const auto& [name, schema] : request["properties"].items()) {
    if (name == "field_id" || name == "name" || name == "robot") continue;
    EXPECT_EQ(schema["default"], decoded[name]) << name;
  }
  for (const auto& [member, schema] : request["properties"]["robot"]["properties"].items()) {
    EXPECT_EQ(schema["default"], decoded["robot"][member]) << member;
  }
  EXPECT_EQ(request["additionalProperties"], false);
  EXPECT_EQ(request["properties"]["robot"]["additionalProperties"], false);
  EXPECT_EQ(request["required"], json::array({"field_id"}));
}

TEST(PlanParamsTable, AMissionsParamsSchemaRequiresEveryKeyTheEncoderWrites) {
  const json schema = ServedSchemas()["PlanParams"];
  const json written = PlanParamsToJson(PlanParams{});
  json keys = json::array();
  for (const auto& [name, value] : written.items()) keys.push_back(name);
  json required = schema["required"];
  std::sort(required.begin(), required.end());
  EXPECT_EQ(required, keys);
  json robot_keys = json::array();
  for (const auto& [name, value] : written["robot"].items()) robot_keys.push_back(name);
  json robot_required = schema["properties"]["robot"]["required"];
  std::sort(robot_required.begin(), robot_required.end());
  EXPECT_EQ(robot_required, robot_keys);
}

// The robot's rule between members comes back from RobotParams::Check() with the member, not
// parsed out of its message: at the shorthand that set it, or in robot {...}.
TEST(PlanParamsTable, TheRobotsRulePointsAtTheMemberOrItsShorthand) {
  ApiResult<PlanParams> shorthand = PlanParamsFromJson(json{{"cruise_speed_mps", 4}});
  ASSERT_FALSE(shorthand.ok());
  EXPECT_EQ(shorthand.error().pointer, "/cruise_speed_mps");
  EXPECT_NE(shorthand.error().detail.find("exceeds max_speed_mps"), std::string::npos);
  PlanParams defaults;
  defaults.robot.cruise_speed_mps = 20;  // a caller's default outside the plausible range
  ApiResult<PlanParams> from_defaults = PlanParamsFromJson(json::object(), defaults);
  ASSERT_FALSE(from_defaults.ok());
  EXPECT_EQ(from_defaults.error().pointer, "/robot/cruise_speed_mps");
  EXPECT_EQ(from_defaults.error().code, StatusCode::kOutOfRange);
}

TEST(PlanParamsTable, OutOfBoundsDetailsStateTheBoundsAndTheValue) {
  ApiResult<PlanParams> step = PlanParamsFromJson(json{{"sample_step_m", 0.5}});
  ASSERT_FALSE(step.ok());
  EXPECT_EQ(step.error().detail, "must be within [0.001, 0.1] m, not 0.5");
  ApiResult<PlanParams> speed = PlanParamsFromJson(json{{"robot", {{"max_speed_mps", 300}}}});
  ASSERT_FALSE(speed.ok());
  EXPECT_EQ(speed.error().detail,
            "must be within [0.05, 10] m/s, a field robot's plausible range, not 300");
}

std::string Between(const std::string& text, const std::string& begin, const std::string& end) {
  const std::size_t from = text.find(begin);
  const std::size_t to = text.find(end);
  if (from == std::string::npos || to == std::string::npos || to < from) return "";
  return text.substr(from + begin.size(), to - from - begin.size());
}

TEST(PlanParamsTable, DocsHoldTheGeneratedTable) {
  std::ifstream in(std::string(FURROW_SOURCE_DIR) + "/docs/api.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string committed =
      Between(text.str(), "<!-- plan-params-table: begin -->\n", "<!-- plan-params-table: end -->");
  EXPECT_EQ(committed, PlanParamsMarkdown())
      << "docs/api.md's plan parameters table is not the generated one; replace it with:\n"
      << PlanParamsMarkdown();
}

}  // namespace
}  // namespace furrow::api
