// The robot model over HTTP: POST /v1/missions with a bad robot member is a 422 problem+json
// pointing at it (from the decoder or, for the margin, from the planner's located error) and
// stores nothing; a good one travels into the mission's params; a hopeless turning radius is
// refused by the work estimate, naming the limit.
#include "api/codec.h"
#include "server/api_fixture.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

class RobotModelApiTest : public ApiTest {};

TEST_F(RobotModelApiTest, EachBadRobotMemberIs422AtItsPointerAndStoresNothing) {
  const int64_t field = CreateField(PaperFieldJson());
  struct Case {
    json robot;
    const char* pointer;
    const char* detail;
  };
  const json bow_tie = json::array({{-0.05, -0.15}, {0.35, 0.15}, {0.35, -0.15}, {-0.05, 0.15}});
  const json ahead = json::array({{0.05, -0.15}, {0.35, -0.15}, {0.35, 0.15}, {0.05, 0.15}});
  const Case cases[] = {
      {{{"width_m", -0.3}}, "/robot/width_m", "must be positive"},
      {{{"length_m", 0}}, "/robot/length_m", "must be positive"},
      {{{"kinematics", "tracked"}}, "/robot/kinematics", "must be \"car\" or \"differential\""},
      {{{"reverse_allowed", "yes"}}, "/robot/reverse_allowed", "true or false"},
      {{{"max_steering_rate_radps", 1000}}, "/robot/max_steering_rate_radps", "plausible range"},
      {{{"clearance_m", -0.05}}, "/robot/clearance_m", "must be at least 0"},
      {{{"footprint", bow_tie}}, "/robot/footprint", "self-intersection"},
      {{{"footprint", ahead}}, "/robot/footprint", "does not contain the reference point"},
      {{{"footprint", {{0, 0}, {1, 0}}}}, "/robot/footprint", "fewer than 3 distinct vertices"},
      {{{"footprint", "box"}}, "/robot/footprint", "array of [x, y] points"},
      // The paper's field is 15 m across at the default sweep: 0.3 m + 2 x 8 m does not fit.
      {{{"clearance_m", 8}}, "/robot/clearance_m", "wider than the field across the sweep"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.robot.dump());
    ExpectProblem(Call("POST", "/v1/missions", operator_,
                       json{{"field_id", field}, {"robot", c.robot}}.dump()),
                  422, c.pointer, c.detail);
  }
  EXPECT_EQ(Count("missions"), 0u);
}

TEST_F(RobotModelApiTest, TheMissionCarriesTheRobotModel) {
  const int64_t field = CreateField(PaperFieldJson());
  const json footprint =
      json::array({{-0.05, -0.15}, {0.3, -0.15}, {0.35, 0.0}, {0.3, 0.15}, {-0.05, 0.15}});
  const json robot = {{"kinematics", "differential"},
                      {"reverse_allowed", true},
                      {"max_steering_rate_radps", 2.5},
                      {"footprint", footprint},
                      {"clearance_m", 0.08}};
  ClientResponse created =
      Call("POST", "/v1/missions", operator_, json{{"field_id", field}, {"robot", robot}}.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const json params = Json(created)["params"]["robot"];
  for (const auto& [name, value] : robot.items()) EXPECT_EQ(params[name], value) << name;
  // The default robot's mission states its outline: the box with the axles centred.
  ClientResponse plain = Call("POST", "/v1/missions", operator_, json{{"field_id", field}}.dump());
  ASSERT_EQ(plain.status, 201) << plain.body;
  const json defaults = Json(plain)["params"]["robot"];
  EXPECT_EQ(defaults["kinematics"], "car");
  EXPECT_EQ(defaults["footprint"],
            json::array({{-0.05, -0.15}, {0.35, -0.15}, {0.35, 0.15}, {-0.05, 0.15}}));
  EXPECT_TRUE(api::MissionFromJson(Json(created)).ok());
}

// A turning radius of 1,000 km on a 24 m field: the work estimate counts the headland passes
// the turns would need and refuses before any pattern is built (197 s and 790 MB when the
// sample limit was checked only at the end), with the limit in the message.
TEST_F(RobotModelApiTest, AHopelessTurningRadiusIs422NamingTheLimit) {
  const int64_t field = CreateField(PaperFieldJson());
  ExpectProblem(Call("POST", "/v1/missions", operator_,
                     json{{"field_id", field}, {"min_turn_radius_m", 1e6}}.dump()),
                422, "", "headland coverage needs");
  ClientResponse refused = Call("POST", "/v1/missions", operator_,
                                json{{"field_id", field}, {"min_turn_radius_m", 1e6}}.dump());
  EXPECT_NE(refused.body.find("(limit 5000000)"), std::string::npos) << refused.body;
  EXPECT_EQ(Count("missions"), 0u);
}

}  // namespace
}  // namespace furrow::testing
