#include "api/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "api/svg.h"
#include "engine/path.h"
#include "engine/planner.h"

namespace furrow::api {
namespace {

using json = nlohmann::json;

json J(const char* text) {
  return json::parse(text);
}

const char* kSquare = R"({"name": "sq", "boundary": [[0,0],[10,0],[10,10],[0,10]]})";

// Expects a field decoding error at `pointer`.
void ExpectFieldError(const json& j, const std::string& pointer,
                      StatusCode code = StatusCode::kInvalidArgument) {
  ApiResult<Field> r = FieldFromJson(j);
  ASSERT_FALSE(r.ok()) << j.dump();
  EXPECT_EQ(r.error().pointer, pointer) << r.error().ToString();
  EXPECT_EQ(r.error().code, code) << r.error().ToString();
  EXPECT_FALSE(r.error().detail.empty());
  EXPECT_EQ(r.error().ToString().find('\n'), std::string::npos);
}

void ExpectParamsError(const json& j, const std::string& pointer,
                       StatusCode code = StatusCode::kInvalidArgument) {
  ApiResult<PlanParams> r = PlanParamsFromJson(j);
  ASSERT_FALSE(r.ok()) << j.dump();
  EXPECT_EQ(r.error().pointer, pointer) << r.error().ToString();
  EXPECT_EQ(r.error().code, code) << r.error().ToString();
}

// ---- JSON text --------------------------------------------------------------------------------

TEST(ParseJson, ValidText) {
  ApiResult<json> r = ParseJson(R"({"a": [1, 2]})");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)["a"][1], 2);
}

TEST(ParseJson, InvalidTextIsOneLineWithoutPointer) {
  ApiResult<json> r = ParseJson("{\"boundary\": [[0,0],\n[1,");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "");
  EXPECT_NE(r.error().detail.find("invalid JSON"), std::string::npos);
  EXPECT_EQ(r.error().detail.find("json.exception"), std::string::npos);
  EXPECT_EQ(r.error().ToString().find('\n'), std::string::npos);
}

TEST(ParseJson, OverflowingNumberIsOutOfRangeWithItsPointer) {
  ApiResult<json> r = ParseJson("[1e400]");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, StatusCode::kOutOfRange);
  EXPECT_EQ(r.error().pointer, "/0");
  r = ParseJson(R"({"name": "x", "boundary": [[0, 0], [1, 2], [-1e999, 3]]})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/boundary/2/0");
  EXPECT_NE(r.error().detail.find("finite"), std::string::npos) << r.error().detail;
  r = ParseJson(R"({"a/b": {"c": [true, {"d": 1e999}]}})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/a~1b/c/1/d");
}

TEST(ParseJson, DuplicateKeyIsRefusedWithThePointerOfTheRepeat) {
  ApiResult<json> r = ParseJson(R"({"name": "a", "boundary": [], "name": "b"})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, StatusCode::kInvalidArgument);
  EXPECT_EQ(r.error().pointer, "/name");
  EXPECT_NE(r.error().detail.find("duplicate key \"name\""), std::string::npos) << r.error().detail;
  EXPECT_FALSE(IsJsonSyntaxError(r.error()));
  // Nested, inside arrays, escaped keys, and a repeat spelled with an escape.
  r = ParseJson(R"({"robot": {"x": 1}, "o": [{"a": 1}, {"a/b": 1, "a\u002fb": 2}]})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/o/1/a~1b");
  // The same key in sibling objects, or at another depth, is no repeat.
  EXPECT_TRUE(
      ParseJson(R"({"a": {"a": 1}, "b": [{"a": 1}, {"a": 2}], "c": {"a": {"a": 0}}})").ok());
}

TEST(ParseJson, SyntaxErrorsAreTheOnlyOnesWithoutAPointer) {
  ApiResult<json> syntax = ParseJson("{\"a\": ");
  ASSERT_FALSE(syntax.ok());
  EXPECT_TRUE(IsJsonSyntaxError(syntax.error()));
  ApiResult<json> overflow = ParseJson("1e400");
  ASSERT_FALSE(overflow.ok());
  EXPECT_FALSE(IsJsonSyntaxError(overflow.error()));
}

TEST(ParseJson, EmptyTextIsAnError) {
  EXPECT_FALSE(ParseJson("").ok());
}

TEST(ParseJson, BinaryInputGivesAnAsciiDetail) {
  ApiResult<json> r = ParseJson("\xff\xfe\x01");
  ASSERT_FALSE(r.ok());
  for (char c : r.error().detail) {
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << static_cast<int>(static_cast<unsigned char>(c));
  }
}

TEST(Pointer, EscapesTokens) {
  EXPECT_EQ(EscapePointerToken("a/b~c"), "a~1b~0c");
  EXPECT_EQ(EscapePointerToken("plain"), "plain");
}

TEST(ApiError, ToStringJoinsPointerAndDetail) {
  EXPECT_EQ((ApiError{StatusCode::kInvalidArgument, "/a/0", "bad"}).ToString(), "/a/0: bad");
  EXPECT_EQ((ApiError{StatusCode::kInvalidArgument, "", "bad"}).ToString(), "bad");
}

// ---- fields -----------------------------------------------------------------------------------

TEST(FieldCodec, ParsesTheSquare) {
  ApiResult<Field> r = FieldFromJson(J(kSquare));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->name, "sq");
  ASSERT_EQ(r->boundary.size(), 4u);
  EXPECT_EQ(r->boundary[2], Vec2(10, 10));
  EXPECT_TRUE(r->obstacles.empty());
}

TEST(FieldCodec, NameAndObstaclesAreOptional) {
  ApiResult<Field> r = FieldFromJson(J(R"({"boundary": [[0,0],[10,0],[10,10],[0,10]]})"));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->name, "");
}

TEST(FieldCodec, ParsesObstacles) {
  ApiResult<Field> r = FieldFromJson(J(R"({"boundary": [[0,0],[10,0],[10,10],[0,10]],
      "obstacles": [[[2,2],[4,2],[4,4],[2,4]], [[6,6],[8,6],[8,8]]]})"));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->obstacles.size(), 2u);
  EXPECT_EQ(r->obstacles[1][2], Vec2(8, 8));
}

TEST(FieldCodec, NotAnObject) {
  ExpectFieldError(J("[[0,0],[1,0],[1,1]]"), "");
}

TEST(FieldCodec, MissingBoundary) {
  ExpectFieldError(J(R"({"name": "x"})"), "/boundary");
}

TEST(FieldCodec, BoundaryNotAnArray) {
  ExpectFieldError(J(R"({"boundary": {"x": 1}})"), "/boundary");
}

TEST(FieldCodec, PointWithThreeNumbers) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0,1],[10,10],[0,10]]})"), "/boundary/1");
}

TEST(FieldCodec, PointWithOneNumber) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],[10],[0,10]]})"), "/boundary/2");
}

TEST(FieldCodec, PointNotAnArray) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],{"x":10,"y":10},[0,10]]})"), "/boundary/2");
}

TEST(FieldCodec, StringCoordinate) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],["10",10],[0,10]]})"), "/boundary/2/0");
}

TEST(FieldCodec, NullCoordinate) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],[10,null],[0,10]]})"), "/boundary/2/1");
}

TEST(FieldCodec, ObstaclesNotAnArray) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],[10,10],[0,10]], "obstacles": 3})"),
                   "/obstacles");
}

TEST(FieldCodec, ObstacleNotARing) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],[10,10],[0,10]], "obstacles": [[1,2]]})"),
                   "/obstacles/0/0");
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],[10,10],[0,10]], "obstacles": ["ring"]})"),
                   "/obstacles/0");
}

TEST(FieldCodec, BadObstaclePointIsPointedAt) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],[10,10],[0,10]],
      "obstacles": [[[2,2],[4,2],[4,4]], [[6,6],[8,6],[8,8],[true,7]]]})"),
                   "/obstacles/1/3/0");
}

TEST(FieldCodec, NameNotAString) {
  ExpectFieldError(J(R"({"name": 7, "boundary": [[0,0],[10,0],[10,10],[0,10]]})"), "/name");
}

TEST(FieldCodec, NameTooLong) {
  json j = J(kSquare);
  j["name"] = std::string(kMaxFieldNameLength, 'n');
  EXPECT_TRUE(FieldFromJson(j).ok());
  j["name"] = std::string(kMaxFieldNameLength + 1, 'n');
  ExpectFieldError(j, "/name", StatusCode::kOutOfRange);
}

// The bound counts characters, as the OpenAPI maxLength does: 200 two-byte ones fit. A field's
// name keeps what an imported file brings (an empty name, a line break).
TEST(FieldCodec, NameBoundIsInCharactersAndKeepsControlCharacters) {
  json j = J(kSquare);
  std::string name;
  for (std::size_t i = 0; i < kMaxFieldNameLength; ++i) name += "\xc3\xbc";  // ü
  j["name"] = name;
  EXPECT_TRUE(FieldFromJson(j).ok());
  j["name"] = name + "u";
  ExpectFieldError(j, "/name", StatusCode::kOutOfRange);
  for (const char* kept : {"", "north\nfield"}) {
    j["name"] = kept;
    EXPECT_TRUE(FieldFromJson(j).ok()) << kept;
  }
}

TEST(NameCodec, TheMissionRuleRefusesEmptyLongAndControlCharacters) {
  const auto error = [](const json& value) {
    ApiResult<std::string> name = NameFromJson(value, "/name", kMissionNameRule);
    return name.ok() ? std::string("ok") : name.error().ToString();
  };
  EXPECT_EQ(error("Weizen Süd"), "ok");
  EXPECT_EQ(error(7), "/name: must be a string, not number");
  EXPECT_EQ(error(""), "/name: must not be empty");
  EXPECT_EQ(error(std::string(121, 'n')), "/name: is longer than 120 characters");
  EXPECT_EQ(error(std::string(120, 'n')), "ok");
  EXPECT_EQ(error("a\x1f"), "/name: must not hold control characters: U+001F is character 2");
  EXPECT_EQ(error("über\x7f"), "/name: must not hold control characters: U+007F is character 5");
  EXPECT_EQ(error("\xc2\x9f"), "/name: must not hold control characters: U+009F is character 1");
  EXPECT_EQ(error("\xc2\xa0"), "ok");  // U+00A0, no-break space, is not a control character
}

TEST(FieldCodec, UnknownMember) {
  json j = J(kSquare);
  j["obstacle"] = json::array();
  ExpectFieldError(j, "/obstacle");
}

TEST(FieldCodec, UnknownMemberNameIsEscaped) {
  json j = J(kSquare);
  j["a/b"] = 1;
  ExpectFieldError(j, "/a~1b");
}

TEST(FieldCodec, SelfIntersectingBoundaryIsMappedToBoundary) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,10],[10,0],[0,10]]})"), "/boundary");
}

TEST(FieldCodec, TooFewVerticesIsMappedToBoundary) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0]]})"), "/boundary");
}

TEST(FieldCodec, ObstacleOutsideIsMappedToItsIndex) {
  ExpectFieldError(J(R"({"boundary": [[0,0],[10,0],[10,10],[0,10]],
      "obstacles": [[[2,2],[4,2],[4,4]], [[20,20],[30,20],[30,30]]]})"),
                   "/obstacles/1");
}

TEST(FieldCodec, LimitsAreApplied) {
  FieldLimits limits;
  limits.max_vertices = 3;
  ApiResult<Field> r = FieldFromJson(J(kSquare), limits);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, StatusCode::kOutOfRange);
}

TEST(FieldCodec, UncheckedSkipsGeometry) {
  EXPECT_TRUE(FieldFromJsonUnchecked(J(R"({"boundary": [[0,0],[10,10],[10,0],[0,10]]})")).ok());
}

// The pointer and the detail come from the engine's ErrorLocation, not from its message.
TEST(FieldCodec, EngineLocationsMapToPointers) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"boundary": [[0,0],[10,0],[10,10],[0,10],[5,1e9]]})", "/boundary/4"},
      {R"({"boundary": [[0,0],[5,0],[10,0]]})", "/boundary"},
      {R"({"boundary": [[0,0],[10,0],[10,10],[0,10]],
           "obstacles": [[[1,1],[2,1],[2,2]], [[4,4],[6,4],[6,6],[4,6],[5,1e9]]]})",
       "/obstacles/1/4"},
      {R"({"boundary": [[0,0],[10,0],[10,10],[0,10]], "obstacles": [[[8,4],[12,4],[12,6],[8,6]]]})",
       "/obstacles/0"},
      {R"({"boundary": [[0,0],[10,0],[10,10],[0,10]], "obstacles": [[[0,0],[10,0],[10,10],[0,10]]]})",
       "/obstacles"},
  };
  for (const auto& [field, pointer] : cases) {
    ApiResult<Field> r = FieldFromJson(J(field));
    ASSERT_FALSE(r.ok()) << field;
    EXPECT_EQ(r.error().pointer, pointer) << r.error().ToString();
  }
  const ApiError zero = FieldFromJson(J(R"({"boundary": [[0,0],[5,0],[10,0]]})")).error();
  EXPECT_EQ(zero.detail, "zero area");
  EXPECT_EQ(zero.ToString(), "/boundary: zero area");
  // A status without a location keeps its message whole and has no pointer, whatever it reads.
  const ApiError unlocated = FieldErrorFromStatus(Status::InvalidArgument("boundary: zero area"));
  EXPECT_EQ(unlocated.pointer, "");
  EXPECT_EQ(unlocated.detail, "boundary: zero area");
  const ApiError e = FieldErrorFromStatus(Status::OutOfRange("field has 30000 vertices"));
  EXPECT_EQ(e.pointer, "");
  EXPECT_EQ(e.code, StatusCode::kOutOfRange);
}

TEST(FieldCodec, RoundTrip) {
  ApiResult<Field> a = FieldFromJson(J(R"({"name": "rt", "boundary": [[0,0],[10,0],[10,10],[0,10]],
      "obstacles": [[[2,2],[4,2],[4,4]]]})"));
  ASSERT_TRUE(a.ok());
  ApiResult<Field> b = FieldFromJson(FieldToJson(*a));
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  EXPECT_EQ(b->name, "rt");
  EXPECT_EQ(b->boundary, a->boundary);
  EXPECT_EQ(b->obstacles, a->obstacles);
}

// ---- plan parameters --------------------------------------------------------------------------

TEST(PlanParamsCodec, EmptyObjectGivesDefaults) {
  ApiResult<PlanParams> r = PlanParamsFromJson(json::object());
  ASSERT_TRUE(r.ok());
  const PlanParams d;
  EXPECT_EQ(r->swath_width_m, d.swath_width_m);
  EXPECT_EQ(r->order, d.order);
  EXPECT_EQ(r->seed, d.seed);
  EXPECT_EQ(r->robot.min_turn_radius_m, d.robot.min_turn_radius_m);
}

TEST(PlanParamsCodec, ParsesEveryKey) {
  ApiResult<PlanParams> r = PlanParamsFromJson(J(R"({"swath_width_m": 0.5,
      "sweep_angle_deg": 30, "order": "paper", "seed": 42, "cruise_speed_mps": 0.8,
      "robot": {"width_m": 0.5, "length_m": 0.6, "wheelbase_m": 0.4, "max_speed_mps": 2,
                "max_angular_speed_radps": 1.5, "min_turn_radius_m": 0.25,
                "max_accel_mps2": 0.3},
      "headlands": false, "sample_step_m": 0.05, "ga_population": 10, "ga_generations": 20,
      "measure_coverage": false})"));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->swath_width_m, 0.5);
  EXPECT_EQ(r->sweep_angle_deg, 30.0);
  EXPECT_EQ(r->order, CellOrderMethod::kPaper);
  EXPECT_EQ(r->seed, 42u);
  EXPECT_EQ(r->robot.cruise_speed_mps, 0.8);
  EXPECT_EQ(r->robot.width_m, 0.5);
  EXPECT_EQ(r->robot.length_m, 0.6);
  EXPECT_EQ(r->robot.wheelbase_m, 0.4);
  EXPECT_EQ(r->robot.max_speed_mps, 2.0);
  EXPECT_EQ(r->robot.max_angular_speed_radps, 1.5);
  EXPECT_EQ(r->robot.min_turn_radius_m, 0.25);
  EXPECT_EQ(r->robot.max_accel_mps2, 0.3);
  EXPECT_FALSE(r->headlands);
  EXPECT_EQ(r->sample_step_m, 0.05);
  EXPECT_EQ(r->ga_population, 10);
  EXPECT_EQ(r->ga_generations, 20);
  EXPECT_FALSE(r->measure_coverage);
}

// The robot model's members: kinematics, reverse, steering rate, footprint and margin, read and
// written back as they were given.
TEST(PlanParamsCodec, RobotModelMembersRoundTrip) {
  const json request = J(R"({"robot": {"kinematics": "differential", "reverse_allowed": true,
      "max_steering_rate_radps": 1.5, "clearance_m": 0.12,
      "footprint": [[-0.05,-0.15],[0.3,-0.15],[0.35,0],[0.3,0.15],[-0.05,0.15]]}})");
  ApiResult<PlanParams> r = PlanParamsFromJson(request);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->robot.kinematics, Kinematics::kDifferential);
  EXPECT_TRUE(r->robot.reverse_allowed);
  EXPECT_EQ(r->robot.max_steering_rate_radps, 1.5);
  EXPECT_EQ(r->robot.clearance_m, 0.12);
  ASSERT_EQ(r->robot.footprint.size(), 5u);
  EXPECT_EQ(r->robot.footprint[2], Vec2(0.35, 0));
  const json written = PlanParamsToJson(*r);
  for (const auto& [name, value] : request["robot"].items()) {
    EXPECT_EQ(written["robot"][name], value) << name;
  }
  ApiResult<PlanParams> again = PlanParamsFromJson(written);
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  EXPECT_EQ(again->robot.footprint, r->robot.footprint);
}

TEST(PlanParamsCodec, BadRobotModelMembers) {
  ExpectParamsError(J(R"({"robot": {"kinematics": "tracked"}})"), "/robot/kinematics");
  ExpectParamsError(J(R"({"robot": {"kinematics": 1}})"), "/robot/kinematics");
  ExpectParamsError(J(R"({"robot": {"reverse_allowed": 1}})"), "/robot/reverse_allowed");
  ExpectParamsError(J(R"({"robot": {"footprint": [[0, 0], [1]]}})"), "/robot/footprint/1");
  ExpectParamsError(J(R"({"robot": {"footprint": [[-1,-0.1],[1,-0.1],[1,0.1],[-1,0.1]]}})"),
                    "/robot/footprint");  // longer than length_m
  ExpectParamsError(J(R"({"robot": {"clearance_m": -1}})"), "/robot/clearance_m",
                    StatusCode::kOutOfRange);
  json many = json::array();
  for (int k = 0; k <= RobotParams::kMaxFootprintVertices; ++k) many.push_back({0.1, 0.1});
  ExpectParamsError(json{{"robot", {{"footprint", many}}}}, "/robot/footprint",
                    StatusCode::kOutOfRange);
}

TEST(PlanParamsCodec, NotAnObject) {
  ExpectParamsError(J("[1]"), "");
}

TEST(PlanParamsCodec, UnknownKey) {
  ExpectParamsError(J(R"({"swath_width": 0.3})"), "/swath_width");
}

TEST(PlanParamsCodec, BadOrderValue) {
  ExpectParamsError(J(R"({"order": "greedy"})"), "/order");
}

TEST(PlanParamsCodec, OrderNotAString) {
  ExpectParamsError(J(R"({"order": 1})"), "/order");
}

TEST(PlanParamsCodec, NegativeSeed) {
  ExpectParamsError(J(R"({"seed": -1})"), "/seed");
}

TEST(PlanParamsCodec, FractionalSeed) {
  ExpectParamsError(J(R"({"seed": 1.5})"), "/seed");
}

TEST(PlanParamsCodec, SeedAsString) {
  ExpectParamsError(J(R"({"seed": "7"})"), "/seed");
}

TEST(PlanParamsCodec, LargeSeed) {
  ApiResult<PlanParams> r = PlanParamsFromJson(J(R"({"seed": 9007199254740993})"));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->seed, 9007199254740993u);
}

TEST(PlanParamsCodec, SweepAngleSideways) {
  ExpectParamsError(J(R"({"sweep_angle_deg": "sideways"})"), "/sweep_angle_deg");
}

TEST(PlanParamsCodec, SweepAngleWrongType) {
  ExpectParamsError(J(R"({"sweep_angle_deg": [0]})"), "/sweep_angle_deg");
}

TEST(PlanParamsCodec, SweepAngleAuto) {
  ApiResult<PlanParams> r = PlanParamsFromJson(J(R"({"sweep_angle_deg": "auto"})"));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->sweep_angle_deg.has_value());
}

TEST(PlanParamsCodec, SwathWidthString) {
  ExpectParamsError(J(R"({"swath_width_m": "0.3"})"), "/swath_width_m");
}

TEST(PlanParamsCodec, SwathWidthNotPositive) {
  ExpectParamsError(J(R"({"swath_width_m": 0})"), "/swath_width_m");
  ExpectParamsError(J(R"({"swath_width_m": -2})"), "/swath_width_m");
}

TEST(PlanParamsCodec, RobotNotAnObject) {
  ExpectParamsError(J(R"({"robot": 3})"), "/robot");
}

TEST(PlanParamsCodec, RobotUnknownMember) {
  ExpectParamsError(J(R"({"robot": {"wheel_base_m": 0.3}})"), "/robot/wheel_base_m");
}

TEST(PlanParamsCodec, RobotNegativeWidth) {
  ExpectParamsError(J(R"({"robot": {"width_m": -0.3}})"), "/robot/width_m");
}

TEST(PlanParamsCodec, CruiseSpeedAtTopLevelMapsToRobot) {
  ApiResult<PlanParams> r = PlanParamsFromJson(J(R"({"cruise_speed_mps": 1.2})"));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->robot.cruise_speed_mps, 1.2);
}

TEST(PlanParamsCodec, ShorthandContradictingRobot) {
  ExpectParamsError(J(R"({"cruise_speed_mps": 1.2, "robot": {"cruise_speed_mps": 1.0}})"),
                    "/cruise_speed_mps");
  EXPECT_TRUE(PlanParamsFromJson(J(R"({"robot_width_m": 0.4, "robot": {"width_m": 0.4}})")).ok());
}

TEST(PlanParamsCodec, CruiseAboveMaxSpeedPointsAtCruise) {
  ExpectParamsError(J(R"({"robot": {"cruise_speed_mps": 4, "max_speed_mps": 3}})"),
                    "/robot/cruise_speed_mps");
}

// 1e-300 m/s is positive and finite, but planned every speed as 0.0.
TEST(PlanParamsCodec, ImplausibleSpeedsAreOutOfRangeAtTheirPointer) {
  ExpectParamsError(J(R"({"cruise_speed_mps": 1e-300})"), "/cruise_speed_mps",
                    StatusCode::kOutOfRange);
  ExpectParamsError(J(R"({"robot": {"cruise_speed_mps": 1e-300}})"), "/robot/cruise_speed_mps",
                    StatusCode::kOutOfRange);
  ExpectParamsError(J(R"({"robot": {"max_speed_mps": 300, "cruise_speed_mps": 1}})"),
                    "/robot/max_speed_mps", StatusCode::kOutOfRange);
  ExpectParamsError(J(R"({"robot": {"max_accel_mps2": 1e-12}})"), "/robot/max_accel_mps2",
                    StatusCode::kOutOfRange);
  ApiResult<PlanParams> r = PlanParamsFromJson(J(R"({"cruise_speed_mps": 0.001})"));
  ASSERT_FALSE(r.ok());
  std::ostringstream range;
  range << "[" << RobotParams::kSpeedRangeMps.min << ", " << RobotParams::kSpeedRangeMps.max
        << "] m/s";
  EXPECT_NE(r.error().detail.find(range.str()), std::string::npos) << r.error().detail;
}

TEST(PlanParamsCodec, HeadlandsNotABool) {
  ExpectParamsError(J(R"({"headlands": 1})"), "/headlands");
}

TEST(PlanParamsCodec, SampleStepOutOfRange) {
  ExpectParamsError(J(R"({"sample_step_m": 0.5})"), "/sample_step_m", StatusCode::kOutOfRange);
}

TEST(PlanParamsCodec, GaPopulationOutOfRange) {
  ExpectParamsError(J(R"({"ga_population": 0})"), "/ga_population", StatusCode::kOutOfRange);
  ExpectParamsError(J(R"({"ga_generations": 1e9})"), "/ga_generations", StatusCode::kOutOfRange);
}

// Found by fuzz_mission_codec: ga_population 1 was accepted, then refused by the planner's
// ValidatePlanParams (a 422 without a pointer). Every decoded parameter set must plan.
TEST(PlanParamsCodec, GaPopulationOfOneIsRefusedLikeThePlannerDoes) {
  ExpectParamsError(J(R"({"ga_population": 1})"), "/ga_population", StatusCode::kOutOfRange);
  ApiResult<PlanParams> two = PlanParamsFromJson(J(R"({"ga_population": 2})"));
  ASSERT_TRUE(two.ok());
  EXPECT_TRUE(ValidatePlanParams(*two).ok());
}

// Found by fuzz_plan: the planner accepts ga_generations 0 (the seed route only), but the
// mission document it made did not decode ("/params/ga_generations: must be at least 1").
TEST(PlanParamsCodec, ZeroGenerationsDecodeLikeThePlannerAcceptsThem) {
  PlanParams params;
  params.ga_generations = 0;
  ASSERT_TRUE(ValidatePlanParams(params).ok());
  ApiResult<PlanParams> decoded = PlanParamsFromJson(PlanParamsToJson(params));
  ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
  EXPECT_EQ(decoded->ga_generations, 0);
}

TEST(PlanParamsCodec, DefaultsAreOverlaid) {
  PlanParams base;
  base.swath_width_m = 2;
  ApiResult<PlanParams> r = PlanParamsFromJson(J(R"({"seed": 3})"), base);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->swath_width_m, 2);
  EXPECT_EQ(r->seed, 3u);
}

TEST(PlanParamsCodec, RoundTrip) {
  PlanParams p;
  p.swath_width_m = 0.45;
  p.sweep_angle_deg = 12.5;
  p.order = CellOrderMethod::kPaper;
  p.seed = 77;
  p.robot.min_turn_radius_m = 0.2;
  p.robot.cruise_speed_mps = 0.7;
  p.headlands = false;
  p.sample_step_m = 0.08;
  const json j = PlanParamsToJson(p);
  for (const char* key : {"swath_width_m", "robot_width_m", "min_turn_radius_m", "sweep_angle_deg",
                          "order", "seed", "robot", "headlands", "sample_step_m"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["order"], "paper");
  ApiResult<PlanParams> r = PlanParamsFromJson(j);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->swath_width_m, p.swath_width_m);
  EXPECT_EQ(r->sweep_angle_deg, p.sweep_angle_deg);
  EXPECT_EQ(r->order, p.order);
  EXPECT_EQ(r->seed, p.seed);
  EXPECT_EQ(r->robot.min_turn_radius_m, 0.2);
  EXPECT_EQ(r->robot.cruise_speed_mps, 0.7);
  EXPECT_FALSE(r->headlands);
  EXPECT_EQ(r->sample_step_m, 0.08);

  p.sweep_angle_deg = std::nullopt;
  EXPECT_EQ(PlanParamsToJson(p)["sweep_angle_deg"], "auto");
}

// ---- missions ---------------------------------------------------------------------------------

// Two swaths joined by a semicircle turn, a transit to a second cell and a headland pass.
Mission HandBuiltMission() {
  Mission m;
  m.field_name = "hand";
  m.params.swath_width_m = 0.3;
  m.params.sweep_angle_deg = 0;
  m.params.order = CellOrderMethod::kGa;
  m.params.seed = 5;
  const double r = 0.15;
  m.segments.push_back(Segment::Line(SegmentType::kSwath, 1, {0.15, 0.15}, {9.85, 0.15}));
  m.segments.push_back(Segment::Arc(SegmentType::kTurn, 1, {9.85, 0.3}, r, -M_PI / 2, M_PI));
  m.segments.push_back(Segment::Line(SegmentType::kSwath, 1, {9.85, 0.45}, {0.15, 0.45}));
  m.segments.push_back(Segment::Line(SegmentType::kTransit, 0, {0.15, 0.45}, {0.15, 5.15}));
  m.segments.push_back(Segment::Line(SegmentType::kHeadland, 2, {0.15, 5.15}, {4.0, 5.15}));
  m.path = SamplePath(m.segments, m.params.robot, m.params.sample_step_m);
  Cell c1;
  c1.number = 1;
  c1.polygon.outer = {{0, 0}, {10, 0}, {10, 5}, {0, 5}};
  c1.area_m2 = 50;
  c1.neighbours = {2};
  Cell c2;
  c2.number = 2;
  c2.polygon.outer = {{0, 5}, {10, 5}, {10, 10}, {0, 10}};
  c2.polygon.holes = {{{2, 6}, {2, 7}, {3, 7}}};
  c2.area_m2 = 49.5;
  c2.neighbours = {1};
  m.cells = {c1, c2};
  m.order = {1, 2};
  m.stats.path_length_m = 25.1;
  m.stats.working_length_m = 23.25;
  m.stats.turn_length_m = M_PI * r;
  m.stats.transit_length_m = 4.7;
  m.stats.turns = 1;
  m.stats.cells = 2;
  m.stats.coverage_ratio = 0.996;
  m.stats.overlap_ratio = 0.01;
  m.stats.planned_duration_s = 42.5;
  m.stats.planning_ms = 1.25;
  m.stats.non_working_paper_m = 6.1;
  m.stats.non_working_ga_m = 5.2;
  return m;
}

TEST(MissionCodec, HasEveryDocumentedKey) {
  const json j = MissionToJson(HandBuiltMission());
  for (const char* key :
       {"field_name", "params", "segments", "path", "speeds_mps", "stats", "cells", "order"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"swath_width_m", "robot_width_m", "min_turn_radius_m", "sweep_angle_deg",
                          "order", "seed", "robot", "headlands", "sample_step_m"}) {
    EXPECT_TRUE(j["params"].contains(key)) << key;
  }
  for (const char* key : {"path_length_m", "working_length_m", "turn_length_m", "transit_length_m",
                          "turns", "cells", "coverage_ratio", "overlap_ratio", "planned_duration_s",
                          "planning_ms", "non_working_paper_m", "non_working_ga_m"}) {
    EXPECT_TRUE(j["stats"].contains(key)) << key;
  }
  const json& arc = j["segments"][1];
  EXPECT_EQ(arc["type"], "turn");
  EXPECT_EQ(arc["kind"], "arc");
  for (const char* key :
       {"type", "kind", "start", "end", "length_m", "cell", "center", "radius_m", "sweep_rad"}) {
    EXPECT_TRUE(arc.contains(key)) << key;
  }
  EXPECT_FALSE(j["segments"][0].contains("radius_m"));
  EXPECT_EQ(j["path"].size(), j["speeds_mps"].size());
  EXPECT_EQ(j["path"][0].size(), 2u);
  EXPECT_EQ(j["cells"][1]["polygon"]["holes"].size(), 1u);
  EXPECT_EQ(j["order"], json::array({1, 2}));
  EXPECT_FALSE(j.contains("field"));
}

TEST(MissionCodec, PathIsRoundedToATenthOfAMillimetre) {
  const json j = MissionToJson(HandBuiltMission());
  for (const json& p : j["path"]) {
    for (int k = 0; k < 2; ++k) {
      const double v = p[k].get<double>();
      EXPECT_NEAR(v * 1e4, std::round(v * 1e4), 1e-6) << v;
    }
  }
}

TEST(MissionCodec, OptionsOmitPathAndEmbedField) {
  Field field;
  field.name = "f";
  field.boundary = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  MissionJsonOptions options;
  options.include_path = false;
  options.field = &field;
  const json j = MissionToJson(HandBuiltMission(), options);
  EXPECT_FALSE(j.contains("path"));
  EXPECT_FALSE(j.contains("speeds_mps"));
  ASSERT_TRUE(j.contains("field"));
  EXPECT_TRUE(FieldFromJson(j["field"]).ok());
}

TEST(MissionCodec, RoundTrip) {
  const Mission a = HandBuiltMission();
  // Through text, as a file would be.
  ApiResult<json> text = ParseJson(MissionToJson(a).dump());
  ASSERT_TRUE(text.ok());
  ApiResult<Mission> b = MissionFromJson(*text);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  EXPECT_EQ(b->field_name, a.field_name);
  EXPECT_EQ(b->params.swath_width_m, a.params.swath_width_m);
  EXPECT_EQ(b->params.seed, a.params.seed);
  EXPECT_EQ(b->params.sweep_angle_deg, a.params.sweep_angle_deg);
  ASSERT_EQ(b->segments.size(), a.segments.size());
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    const Segment &x = a.segments[i], &y = b->segments[i];
    EXPECT_EQ(x.type, y.type) << i;
    EXPECT_EQ(x.kind, y.kind) << i;
    EXPECT_EQ(x.start, y.start) << i;
    EXPECT_EQ(x.end, y.end) << i;
    EXPECT_EQ(x.length_m, y.length_m) << i;
    EXPECT_EQ(x.cell, y.cell) << i;
    EXPECT_EQ(x.center, y.center) << i;
    EXPECT_EQ(x.radius_m, y.radius_m) << i;
    EXPECT_EQ(x.sweep_rad, y.sweep_rad) << i;
  }
  ASSERT_EQ(b->path.size(), a.path.size());
  EXPECT_EQ(b->path.back().position, a.path.back().position);
  EXPECT_DOUBLE_EQ(b->path.back().s_m, a.path.back().s_m);
  EXPECT_EQ(b->stats.turns, 1);
  EXPECT_EQ(b->stats.non_working_ga_m, 5.2);
  EXPECT_EQ(b->stats.planning_ms, 1.25);
  ASSERT_EQ(b->cells.size(), 2u);
  EXPECT_EQ(b->cells[1].polygon.holes.size(), 1u);
  EXPECT_EQ(b->cells[1].area_m2, 49.5);
  EXPECT_EQ(b->cells[0].neighbours, std::vector<int>{2});
  EXPECT_EQ(b->order, (std::vector<int>{1, 2}));
}

TEST(MissionCodec, PathIsRebuiltNotTrusted) {
  json j = MissionToJson(HandBuiltMission());
  j["path"] = json::array({json::array({99, 99})});
  j["speeds_mps"] = "garbage";
  ApiResult<Mission> m = MissionFromJson(j);
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  EXPECT_EQ(m->path.size(), HandBuiltMission().path.size());
}

TEST(MissionCodec, MissingStatsAreRecomputed) {
  json j = MissionToJson(HandBuiltMission());
  j.erase("stats");
  ApiResult<Mission> m = MissionFromJson(j);
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  EXPECT_EQ(m->stats.turns, 1);
  EXPECT_EQ(m->stats.cells, 2);
  EXPECT_NEAR(m->stats.transit_length_m, 4.7, 1e-9);
  EXPECT_NEAR(m->stats.turn_length_m, M_PI * 0.15, 1e-9);
  EXPECT_GT(m->stats.planned_duration_s, 0);
}

void ExpectMissionError(const json& j, const std::string& pointer) {
  ApiResult<Mission> r = MissionFromJson(j);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, pointer) << r.error().ToString();
}

TEST(MissionCodec, NotAnObject) {
  ExpectMissionError(J("[]"), "");
}

TEST(MissionCodec, MissingParams) {
  json j = MissionToJson(HandBuiltMission());
  j.erase("params");
  ExpectMissionError(j, "/params");
}

TEST(MissionCodec, BadParamIsPointedAtUnderParams) {
  json j = MissionToJson(HandBuiltMission());
  j["params"]["robot"]["width_m"] = "wide";
  ExpectMissionError(j, "/params/robot/width_m");
}

TEST(MissionCodec, AutoSweepAngleIsRejected) {
  json j = MissionToJson(HandBuiltMission());
  j["params"]["sweep_angle_deg"] = "auto";
  ExpectMissionError(j, "/params/sweep_angle_deg");
}

TEST(MissionCodec, MissingSegments) {
  json j = MissionToJson(HandBuiltMission());
  j.erase("segments");
  ExpectMissionError(j, "/segments");
}

TEST(MissionCodec, EmptySegments) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"] = json::array();
  ExpectMissionError(j, "/segments");
}

TEST(MissionCodec, BadSegmentType) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"][1]["type"] = "u-turn";
  ExpectMissionError(j, "/segments/1/type");
}

TEST(MissionCodec, BadSegmentKind) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"][0]["kind"] = "spline";
  ExpectMissionError(j, "/segments/0/kind");
}

TEST(MissionCodec, ArcWithoutRadius) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"][1].erase("radius_m");
  ExpectMissionError(j, "/segments/1/radius_m");
}

TEST(MissionCodec, ArcEndInconsistent) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"][1]["sweep_rad"] = M_PI / 2;
  ExpectMissionError(j, "/segments/1/end");
}

// A reverse segment: refused at its member for the default car (reverse_allowed false),
// accepted and kept for a robot that may back up; the flag must be a boolean.
TEST(MissionCodec, ReverseSegmentNeedsARobotThatMayReverse) {
  json j = MissionToJson(HandBuiltMission());
  EXPECT_FALSE(j["segments"][3].contains("reverse"));  // forwards: no member
  j["segments"][3]["reverse"] = true;
  ApiResult<Mission> refused = MissionFromJson(j);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().pointer, "/segments/3/reverse");
  EXPECT_EQ(refused.error().code, StatusCode::kInvalidArgument);
  EXPECT_NE(refused.error().detail.find("reverse_allowed"), std::string::npos)
      << refused.error().ToString();

  j["params"]["robot"]["reverse_allowed"] = true;
  ApiResult<Mission> accepted = MissionFromJson(j);
  ASSERT_TRUE(accepted.ok()) << accepted.error().ToString();
  EXPECT_TRUE(accepted->segments[3].reverse);
  EXPECT_FALSE(accepted->segments[2].reverse);
  EXPECT_EQ(MissionToJson(*accepted)["segments"][3]["reverse"], true);

  j["segments"][3]["reverse"] = "yes";
  ExpectMissionError(j, "/segments/3/reverse");
}

TEST(MissionCodec, LineLengthInconsistent) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"][0]["length_m"] = 5;
  ExpectMissionError(j, "/segments/0/length_m");
}

TEST(MissionCodec, SegmentsNotContiguous) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"][4]["start"] = json::array({0.15, 5.5});
  j["segments"][4]["length_m"] = 3.85;
  j["segments"][4]["end"] = json::array({4.0, 5.5});
  ExpectMissionError(j, "/segments/4/start");
}

TEST(MissionCodec, SegmentUnknownMember) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"][2]["colour"] = "red";
  ExpectMissionError(j, "/segments/2/colour");
}

TEST(MissionCodec, NegativeCell) {
  json j = MissionToJson(HandBuiltMission());
  j["segments"][2]["cell"] = -1;
  ExpectMissionError(j, "/segments/2/cell");
}

TEST(MissionCodec, OrderNamesUnknownCell) {
  json j = MissionToJson(HandBuiltMission());
  j["order"] = json::array({1, 7});
  ExpectMissionError(j, "/order/1");
}

TEST(MissionCodec, BadStat) {
  json j = MissionToJson(HandBuiltMission());
  j["stats"]["turns"] = 1.5;
  ExpectMissionError(j, "/stats/turns");
}

TEST(MissionCodec, BadCellPolygon) {
  json j = MissionToJson(HandBuiltMission());
  j["cells"][0]["polygon"]["outer"][2] = json::array({1, 2, 3});
  ExpectMissionError(j, "/cells/0/polygon/outer/2");
}

TEST(MissionCodec, UnknownTopLevelMembersAreIgnored) {
  json j = MissionToJson(HandBuiltMission());
  j["written_by"] = "a newer furrow";
  EXPECT_TRUE(MissionFromJson(j).ok());
}

// ---- SVG --------------------------------------------------------------------------------------

Field HandBuiltField() {
  Field f;
  f.name = "hand <&> field";
  f.boundary = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  f.obstacles = {{{2, 6}, {2, 7}, {3, 7}}};
  return f;
}

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t pos = text.find(needle); pos != std::string::npos;
       pos = text.find(needle, pos + 1)) {
    ++n;
  }
  return n;
}

TEST(Svg, StartsWithSvgAndEndsClosed) {
  const std::string svg = RenderMissionSvg(HandBuiltMission(), HandBuiltField());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("viewBox="), std::string::npos);
}

TEST(Svg, ContainsCellNumbers) {
  const std::string svg = RenderMissionSvg(HandBuiltMission(), HandBuiltField());
  EXPECT_NE(svg.find("class=\"cell-number\""), std::string::npos);
  EXPECT_NE(svg.find(">1</text>"), std::string::npos);
  EXPECT_NE(svg.find(">2</text>"), std::string::npos);
  EXPECT_EQ(Count(svg, "class=\"cell\""), 2u);
}

TEST(Svg, OneElementPerSegmentTypePresent) {
  const std::string svg = RenderMissionSvg(HandBuiltMission(), HandBuiltField());
  for (const char* type : {"swath", "turn", "transit", "headland"}) {
    EXPECT_EQ(Count(svg, std::string("class=\"seg seg-") + type + "\""), 1u) << type;
  }
  Mission only_swaths = HandBuiltMission();
  only_swaths.segments.resize(1);
  const std::string svg2 = RenderMissionSvg(only_swaths, HandBuiltField());
  EXPECT_EQ(Count(svg2, "class=\"seg seg-swath\""), 1u);
  EXPECT_EQ(Count(svg2, "class=\"seg seg-turn\""), 0u);
  EXPECT_EQ(Count(svg2, "class=\"seg seg-transit\""), 0u);
}

TEST(Svg, DrawsObstaclesArcsLegendAndScale) {
  const std::string svg = RenderMissionSvg(HandBuiltMission(), HandBuiltField());
  EXPECT_EQ(Count(svg, "<path class=\"obstacle\""), 1u);
  EXPECT_NE(svg.find(" A0.15 0.15 0 0 0 "), std::string::npos);  // the CCW semicircle
  EXPECT_NE(svg.find("id=\"legend\""), std::string::npos);
  EXPECT_NE(svg.find(" m</text>"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
}

TEST(Svg, FlipsTheYAxis) {
  Mission m = HandBuiltMission();
  const std::string svg = RenderMissionSvg(m, HandBuiltField());
  // The boundary's corner (10, 10) is drawn at (10, -10).
  EXPECT_NE(svg.find("L10 -10"), std::string::npos);
}

TEST(Svg, EscapesText) {
  Mission m = HandBuiltMission();
  m.field_name = "";
  const std::string svg = RenderMissionSvg(m, HandBuiltField());
  EXPECT_NE(svg.find("hand &lt;&amp;&gt; field"), std::string::npos);
  EXPECT_EQ(svg.find("<&>"), std::string::npos);
}

TEST(Svg, EmptyMissionDoesNotCrash) {
  const std::string svg = RenderMissionSvg(Mission{}, Field{});
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
}

}  // namespace
}  // namespace furrow::api
