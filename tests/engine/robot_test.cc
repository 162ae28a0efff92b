// RobotParams::Check() and Validate(): positive, finite and plausible parameters, and the
// member at fault.
#include "engine/robot.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace furrow
