// The turning-radius sweep (radius_sweep.h): at every minimum turning radius from 0.15 m to
// 1,000 km, on the paper field and the farm field, with the paper's car and the 3 m drill, Plan()
// either returns a mission the car can drive (curvature-bounded, tangent-continuous, no stop
// inside, the centre in C, body and margin inside the free area) or refuses it naming the
// turning radius as the parameter at fault, with a message saying why. How long each takes is
// the bench's (tests/bench/radius_sweep_bench.cc), not asserted here.
#include "engine/radius_sweep.h"

#include <gtest/gtest.h>

#include <cctype>
#include <regex>
#include <string>
#include <tuple>

#include "engine/drivable_checks.h"
#include "engine/planner.h"

namespace furrow {
namespace {

using SweepPoint = std::tuple<size_t, double>;  // index into SweepCases(), radius (m)

class RadiusSweepTest : public ::testing::TestWithParam<SweepPoint> {};

TEST_P(RadiusSweepTest, PlansADrivableMissionOrRefusesNamingTheTurningRadius) {
  const auto [case_index, radius_m] = GetParam();
  const testing::SweepCase c = testing::SweepCases()[case_index];
  const StatusOr<Mission> m = Plan(c.field, c.ParamsAt(radius_m));
  if (m.ok()) {
    EXPECT_EQ(m->params.robot.min_turn_radius_m, radius_m);
    testing::ExpectCurvatureBounded(c.field, *m);
    testing::ExpectBodyInside(c.field, *m);
    return;
  }
  const Status& refusal = m.status();
  SCOPED_TRACE(refusal.ToString());
  // A 422 for the request, not a planner defect: bad input or over a work limit.
  EXPECT_TRUE(refusal.code() == StatusCode::kInvalidArgument ||
              refusal.code() == StatusCode::kResourceExhausted);
  ASSERT_NE(refusal.location(), nullptr) << "a refusal with no parameter named";
  EXPECT_EQ(refusal.location()->part, ErrorLocation::Part::kParameter);
  EXPECT_EQ(refusal.location()->name, "robot.min_turn_radius_m");
  // The why: what the radius makes impossible (no join, too much work) and the remedy.
  EXPECT_NE(refusal.location()->detail.find("use a smaller min_turn_radius_m"), std::string::npos);
}

std::string PointName(const ::testing::TestParamInfo<SweepPoint>& info) {
  const auto [case_index, radius_m] = info.param;
  const testing::SweepCase c = testing::SweepCases()[case_index];
  std::string radius = ::testing::PrintToString(radius_m);
  for (char& ch : radius) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return c.field.name + "_" + c.robot_name + "_r" + radius;
}

INSTANTIATE_TEST_SUITE_P(FieldsRobotsRadii, RadiusSweepTest,
                         ::testing::Combine(::testing::Range<size_t>(0,
                                                                     testing::SweepCases().size()),
                                            ::testing::ValuesIn(testing::kSweepRadiiM)),
                         PointName);

bool InsideBoundingBox(const Ring& ring, const Vec2& p) {
  Vec2 low = ring.front(), high = ring.front();
  for (const Vec2& v : ring) {
    low = low.cwiseMin(v);
    high = high.cwiseMax(v);
  }
  return p.x() >= low.x() && p.y() >= low.y() && p.x() <= high.x() && p.y() <= high.y();
}

// The bench's case beyond the sweep: the 3 m drill on the paper field cannot pass below the
// obstacle that splits it (3 m from the wall) to reach the far cells. The refusal names no
// parameter (no one value is at fault) but the places, in the field's own coordinates (they
// were the sweep frame's, off the field).
TEST(RadiusSweepTest, ADrillThatCannotPassOnThePaperFieldIsRefusedNamingPlacesInTheField) {
  const Field field = testing::PaperField();
  const StatusOr<Mission> m = Plan(field, testing::DrillParams());
  ASSERT_FALSE(m.ok());
  const std::string message = m.status().message();
  EXPECT_NE(m.status().code(), StatusCode::kInternal) << message;
  EXPECT_NE(message.find("cannot be reached"), std::string::npos) << message;
  const std::regex point(R"(\((-?[0-9.]+), (-?[0-9.]+)\))");
  int points = 0;
  for (auto it = std::sregex_iterator(message.begin(), message.end(), point);
       it != std::sregex_iterator(); ++it, ++points) {
    const double x = std::stod((*it)[1]), y = std::stod((*it)[2]);
    EXPECT_TRUE(InsideBoundingBox(field.boundary, Vec2(x, y))) << (*it)[0] << " lies off the field";
  }
  EXPECT_EQ(points, 2) << message;  // the exit and the entry
}

}  // namespace
}  // namespace furrow
