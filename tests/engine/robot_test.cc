// RobotParams::Check() and Validate(): positive, finite and plausible parameters, and the
// member at fault; the robot model's kinematics, outline and margin.
#include "engine/robot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace furrow {
namespace {

TEST(RobotParamsTest, DefaultsAreValid) {
  EXPECT_TRUE(RobotParams().Validate().ok());
}

// A speed that is positive but absurd (1e-300 m/s planned every speed as 0.0) is out of range,
// and the message states the range.
TEST(RobotParamsTest, SpeedsOutsideThePlausibleRangeAreOutOfRange) {
  struct Case {
    double RobotParams::*member;
    const char* name;
    double value;
    PlausibleRange range;
  };
  const Case cases[] = {
      {&RobotParams::cruise_speed_mps, "cruise_speed_mps", 1e-300, RobotParams::kSpeedRangeMps},
      {&RobotParams::cruise_speed_mps, "cruise_speed_mps", 0.01, RobotParams::kSpeedRangeMps},
      {&RobotParams::max_speed_mps, "max_speed_mps", 340, RobotParams::kSpeedRangeMps},
      {&RobotParams::max_angular_speed_radps, "max_angular_speed_radps", 1e-9,
       RobotParams::kAngularSpeedRangeRadps},
      {&RobotParams::max_accel_mps2, "max_accel_mps2", 1e6, RobotParams::kAccelRangeMps2},
  };
  for (const Case& c : cases) {
    RobotParams robot;
    robot.*c.member = c.value;
    const RobotParams::Issue issue = robot.Check();
    const Status& status = issue.status;
    SCOPED_TRACE(c.name);
    ASSERT_FALSE(status.ok());
    EXPECT_STREQ(issue.member, c.name);
    EXPECT_EQ(status.code(), StatusCode::kOutOfRange);
    const std::string& message = status.message();
    EXPECT_EQ(message.rfind(std::string("robot ") + c.name + " ", 0), 0u) << message;
    std::ostringstream range;
    range << "[" << c.range.min << ", " << c.range.max << "]";
    EXPECT_NE(message.find(range.str()), std::string::npos) << message;
  }
}

TEST(RobotParamsTest, TheRangeEndsAreAccepted) {
  RobotParams slow;
  slow.max_speed_mps = slow.cruise_speed_mps = RobotParams::kSpeedRangeMps.min;
  slow.max_angular_speed_radps = RobotParams::kAngularSpeedRangeRadps.min;
  slow.max_accel_mps2 = RobotParams::kAccelRangeMps2.min;
  EXPECT_TRUE(slow.Validate().ok()) << slow.Validate().ToString();
  RobotParams fast;
  fast.max_speed_mps = fast.cruise_speed_mps = RobotParams::kSpeedRangeMps.max;
  fast.max_angular_speed_radps = RobotParams::kAngularSpeedRangeRadps.max;
  fast.max_accel_mps2 = RobotParams::kAccelRangeMps2.max;
  EXPECT_TRUE(fast.Validate().ok()) << fast.Validate().ToString();
}

TEST(RobotParamsTest, NonPositiveAndCruiseAboveMaxAreInvalid) {
  RobotParams robot;
  robot.max_accel_mps2 = NAN;
  EXPECT_EQ(robot.Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(robot.Check().member, "max_accel_mps2");
  robot = RobotParams();
  robot.cruise_speed_mps = robot.max_speed_mps + 1;
  EXPECT_EQ(robot.Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(robot.Check().member, "cruise_speed_mps");
  EXPECT_EQ(RobotParams().Check().member, nullptr);
}

// The default robot is the paper's: car-like, 0.4 x 0.3 m, 3 m/s, 2 rad/s, a margin of 5 cm at
// least; its outline is the box with the axles centred, around the rear axle.
TEST(RobotModelTest, TheDefaultIsThePapersCarLikeRobot) {
  const RobotParams robot;
  EXPECT_EQ(robot.kinematics, Kinematics::kCar);
  EXPECT_FALSE(robot.reverse_allowed);
  EXPECT_EQ(robot.length_m, 0.4);
  EXPECT_EQ(robot.width_m, 0.3);
  EXPECT_EQ(robot.max_speed_mps, 3.0);
  EXPECT_EQ(robot.max_angular_speed_radps, 2.0);
  EXPECT_GE(robot.clearance_m, 0.05);
  const Ring outline = robot.Outline();
  ASSERT_EQ(outline.size(), 4u);
  EXPECT_NEAR(SignedArea(outline), 0.4 * 0.3, 1e-12);  // counter-clockwise
  double x_min = 1, x_max = -1, y_max = 0;
  for (const Vec2& p : outline) {
    x_min = std::min(x_min, p.x());
    x_max = std::max(x_max, p.x());
    y_max = std::max(y_max, std::abs(p.y()));
  }
  // (0.4 - 0.3) / 2 = 5 cm of body behind the rear axle and ahead of the front one.
  EXPECT_NEAR(x_min, -0.05, 1e-12);
  EXPECT_NEAR(x_max, 0.35, 1e-12);
  EXPECT_NEAR(y_max, 0.15, 1e-12);
}

TEST(RobotModelTest, ADifferentialRobotsBoxIsCentredOnItsAxle) {
  RobotParams robot;
  robot.kinematics = Kinematics::kDifferential;
  robot.wheelbase_m = 1.0;  // meaningless without steering: no rule ties it to the length
  ASSERT_TRUE(robot.Validate().ok()) << robot.Validate().ToString();
  for (const Vec2& p : robot.Outline()) EXPECT_NEAR(std::abs(p.x()), 0.2, 1e-12);
}

TEST(RobotModelTest, KinematicsNamesRoundTrip) {
  for (Kinematics k : {Kinematics::kCar, Kinematics::kDifferential}) {
    EXPECT_EQ(ParseKinematics(KinematicsName(k)), k);
  }
  EXPECT_FALSE(ParseKinematics("tracked").has_value());
  EXPECT_FALSE(ParseKinematics("Car").has_value());
}

// Each rule of the model names its member.
TEST(RobotModelTest, EachRuleNamesItsMember) {
  struct Case {
    const char* what;
    void (*change)(RobotParams*);
    const char* member;
    StatusCode code;
    const char* fragment;
  };
  const Case cases[] = {
      {"negative margin", [](RobotParams* r) { r->clearance_m = -0.01; }, "clearance_m",
       StatusCode::kInvalidArgument, "clearance_m must be zero or positive"},
      {"non-finite margin", [](RobotParams* r) { r->clearance_m = INFINITY; }, "clearance_m",
       StatusCode::kInvalidArgument, "clearance_m must be zero or positive"},
      {"steering rate 0", [](RobotParams* r) { r->max_steering_rate_radps = 0; },
       "max_steering_rate_radps", StatusCode::kInvalidArgument, "must be positive and finite"},
      {"steering rate absurd", [](RobotParams* r) { r->max_steering_rate_radps = 500; },
       "max_steering_rate_radps", StatusCode::kOutOfRange, "plausible range"},
      {"NaN length", [](RobotParams* r) { r->length_m = NAN; }, "length_m",
       StatusCode::kInvalidArgument, "must be positive and finite"},
      {"car axles outside the box", [](RobotParams* r) { r->wheelbase_m = 0.5; }, "wheelbase_m",
       StatusCode::kInvalidArgument, "rear axle"},
      {"bow-tie footprint",
       [](RobotParams* r) {
         r->footprint = {{-0.05, -0.15}, {0.35, 0.15}, {0.35, -0.15}, {-0.05, 0.15}};
       },
       "footprint", StatusCode::kInvalidArgument, "self-intersection"},
      {"footprint of two points",
       [](RobotParams* r) {
         r->footprint = {{-0.05, -0.1}, {0.3, 0.1}};
       },
       "footprint", StatusCode::kInvalidArgument, "fewer than 3 distinct vertices"},
      {"footprint ahead of the axle",
       [](RobotParams* r) {
         r->footprint = {{0.05, -0.15}, {0.35, -0.15}, {0.35, 0.15}, {0.05, 0.15}};
       },
       "footprint", StatusCode::kInvalidArgument, "does not contain the reference point"},
      {"footprint wider than width_m",
       [](RobotParams* r) {
         r->footprint = {{-0.05, -0.2}, {0.35, -0.2}, {0.35, 0.2}, {-0.05, 0.2}};
       },
       "footprint", StatusCode::kInvalidArgument, "beyond width_m / 2"},
      {"footprint longer than length_m",
       [](RobotParams* r) {
         r->footprint = {{-0.2, -0.15}, {0.35, -0.15}, {0.35, 0.15}, {-0.2, 0.15}};
       },
       "footprint", StatusCode::kInvalidArgument, "more than length_m"},
      {"footprint with a non-finite vertex",
       [](RobotParams* r) {
         r->footprint = {{-0.05, -0.15}, {NAN, -0.15}, {0.35, 0.15}};
       },
       "footprint", StatusCode::kInvalidArgument, "vertex 1 has a non-finite coordinate"},
      {"footprint of too many vertices",
       [](RobotParams* r) {
         for (int k = 0; k <= RobotParams::kMaxFootprintVertices; ++k) {
           const double a = 2 * M_PI * k / (RobotParams::kMaxFootprintVertices + 1);
           r->footprint.push_back({0.1 + 0.1 * std::cos(a), 0.1 * std::sin(a)});
         }
       },
       "footprint", StatusCode::kOutOfRange, "the limit is"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    RobotParams robot;
    c.change(&robot);
    const RobotParams::Issue issue = robot.Check();
    ASSERT_FALSE(issue.status.ok());
    EXPECT_STREQ(issue.member, c.member);
    EXPECT_EQ(issue.status.code(), c.code) << issue.status.ToString();
    EXPECT_NE(issue.status.message().find(c.fragment), std::string::npos) << issue.status.message();
  }
}

// A footprint is the outline when given; a robot without rear overhang has its axle on the
// outline's edge, which counts as inside. A margin of 0 is allowed.
TEST(RobotModelTest, AGivenFootprintIsTheOutline) {
  RobotParams robot;
  robot.footprint = {{0, -0.15}, {0.35, -0.15}, {0.4, 0}, {0.35, 0.15}, {0, 0.15}};
  robot.clearance_m = 0;
  ASSERT_TRUE(robot.Validate().ok()) << robot.Validate().ToString();
  EXPECT_EQ(robot.Outline().size(), 5u);
  EXPECT_GT(SignedArea(robot.Outline()), 0);
  std::reverse(robot.footprint.begin(), robot.footprint.end());  // clockwise in, ccw out
  EXPECT_GT(SignedArea(robot.Outline()), 0);
}

}  // namespace
}  // namespace furrow
