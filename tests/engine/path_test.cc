#include "engine/path.h"

#include <gtest/gtest.h>

#include <cmath>

namespace furrow {
namespace {

RobotParams TestRobot() {
  RobotParams r;
  r.cruise_speed_mps = 1.0;
  r.max_speed_mps = 3.0;
  r.max_angular_speed_radps = 2.0;
  r.max_accel_mps2 = 0.5;
  return r;
}

// A line east, a counter-clockwise quarter arc of radius 0.3 m (its limit 2 / (1 / 0.3) = 0.6 m/s
// is below cruise), then a line north: tangent-continuous, no kinks.
std::vector<Segment> LineArcLine() {
  std::vector<Segment> segs;
  segs.push_back(Segment::Line(SegmentType::kSwath, 1, {0, 0}, {5, 0}));
  segs.push_back(Segment::Arc(SegmentType::kTurn, 1, {5, 0.3}, 0.3, -M_PI / 2, M_PI / 2));
  segs.push_back(Segment::Line(SegmentType::kSwath, 1, segs.back().end, {5.3, 5.3}));
  return segs;
}

TEST(PathTest, SpacingAtMostStepAndEndsExact) {
  const auto segs = LineArcLine();
  const double step = 0.1;
  const auto path = SamplePath(segs, TestRobot(), step);
  ASSERT_GT(path.size(), 2u);
  EXPECT_EQ(path.front().position, segs.front().start);
  EXPECT_EQ(path.back().position, segs.back().end);
  for (size_t i = 1; i < path.size(); ++i) {
    const double gap = (path[i].position - path[i - 1].position).norm();
    EXPECT_LE(gap, step + 1e-12) << "at sample " << i;
    EXPECT_GT(gap, 1e-6) << "duplicate sample at " << i;
  }
  // Sample count: ceil(len / step) pieces per segment, no duplicates at joints.
  size_t pieces = 0;
  for (const auto& s : segs) pieces += static_cast<size_t>(std::ceil(s.length_m / step - 1e-9));
  EXPECT_EQ(path.size(), pieces + 1);
}

TEST(PathTest, PositionsHeadingsAndSegmentsMatchTheSegments) {
  const auto segs = LineArcLine();
  const auto path = SamplePath(segs, TestRobot(), 0.05);
  double base = 0;
  int seg = 0;
  for (const auto& p : path) {
    while (seg + 1 < static_cast<int>(segs.size()) && p.segment > seg) base += segs[seg++].length_m;
    ASSERT_EQ(p.segment, seg);
    const double local = p.s_m - base;
    EXPECT_NEAR((segs[seg].PointAt(local) - p.position).norm(), 0, 1e-9);
    EXPECT_NEAR(WrapAngle(segs[seg].HeadingAt(local) - p.heading_rad), 0, 1e-9);
    EXPECT_DOUBLE_EQ(p.curvature_1pm, segs[seg].Curvature());
  }
}

TEST(PathTest, ArcSpeedsRespectAngularLimit) {
  const RobotParams robot = TestRobot();
  const auto segs = LineArcLine();
  const auto path = SamplePath(segs, robot, 0.1);
  int on_arc = 0;
  for (const auto& p : path) {
    EXPECT_LE(p.speed_mps * std::abs(p.curvature_1pm), robot.max_angular_speed_radps + 1e-9);
    if (p.segment == 1) {
      ++on_arc;
      EXPECT_LE(p.speed_mps * (1 / 0.3), robot.max_angular_speed_radps + 1e-9);
    }
  }
  EXPECT_GT(on_arc, 3);
  // The joint samples at both ends of the arc lie on it: they obey the arc's limit too.
  for (size_t i = 1; i < path.size(); ++i) {
    if (path[i].segment != path[i - 1].segment) {
      EXPECT_LE(path[i - 1].speed_mps, 0.6 + 1e-9) << "joint before sample " << i;
    }
  }
}

TEST(PathTest, AccelerationBoundAndRestAtEnds) {
  const RobotParams robot = TestRobot();
  const auto path = SamplePath(LineArcLine(), robot, 0.1);
  EXPECT_EQ(path.front().speed_mps, 0);
  EXPECT_EQ(path.back().speed_mps, 0);
  double vmax = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double ds = path[i].s_m - path[i - 1].s_m;
    const double dv2 =
        path[i].speed_mps * path[i].speed_mps - path[i - 1].speed_mps * path[i - 1].speed_mps;
    EXPECT_LE(std::abs(dv2), 2 * robot.max_accel_mps2 * ds + 1e-9) << "at sample " << i;
    EXPECT_LE(path[i].speed_mps, robot.cruise_speed_mps + 1e-12);
    vmax = std::max(vmax, path[i].speed_mps);
  }
  EXPECT_NEAR(vmax, robot.cruise_speed_mps, 1e-12);  // 5 m lines reach cruise
}

TEST(PathTest, KinkStopsTheRobot) {
  std::vector<Segment> segs;
  segs.push_back(Segment::Line(SegmentType::kTransit, 0, {0, 0}, {4, 0}));
  segs.push_back(Segment::Line(SegmentType::kTransit, 0, {4, 0}, {4, 4}));
  const auto path = SamplePath(segs, TestRobot(), 0.1);
  bool found = false;
  for (const auto& p : path) {
    if ((p.position - Vec2(4, 0)).norm() < 1e-12) {
      found = true;
      EXPECT_EQ(p.speed_mps, 0);
    }
  }
  EXPECT_TRUE(found);
  // A bend of half a degree is not a kink.
  segs[1] =
      Segment::Line(SegmentType::kTransit, 0, {4, 0},
                    Vec2(4, 0) + 4 * Vec2(std::cos(0.5 * M_PI / 180), std::sin(0.5 * M_PI / 180)));
  const auto smooth = SamplePath(segs, TestRobot(), 0.1);
  for (const auto& p : smooth) {
    if ((p.position - Vec2(4, 0)).norm() < 1e-12) {
      EXPECT_GT(p.speed_mps, 0.5);
    }
  }
}

// Where the curvature flips (an S of two 0.5 m arcs), a car slows so that its wheels, turning
// at max_steering_rate_radps, swing over within a few centimetres: the joint's speed follows
// the steering rate; a differential robot (no wheels to steer) keeps the arcs' speed.
TEST(PathTest, ACarSlowsWhereTheCurvatureFlipsByItsSteeringRate) {
  std::vector<Segment> segs;
  segs.push_back(Segment::Arc(SegmentType::kTransit, 0, {0, 0.5}, 0.5, -M_PI / 2, M_PI / 2));
  segs.push_back(Segment::Arc(SegmentType::kTransit, 0, {1, 0.5}, 0.5, M_PI, -M_PI / 2));
  auto joint_speed = [&](const RobotParams& robot) {
    for (const PathSample& p : SamplePath(segs, robot, 0.05)) {
      if ((p.position - Vec2(0.5, 0.5)).norm() < 1e-9) return p.speed_mps;
    }
    ADD_FAILURE() << "no sample at the joint";
    return -1.0;
  };
  RobotParams car = TestRobot();
  car.max_accel_mps2 = 10;  // the ramps from the ends do not reach the joint
  const double arc_limit_mps = car.max_angular_speed_radps * 0.5;
  const double slow_mps = joint_speed(car);
  EXPECT_GT(slow_mps, 0);
  EXPECT_LT(slow_mps, 0.5 * arc_limit_mps);
  car.max_steering_rate_radps *= 2;
  EXPECT_NEAR(joint_speed(car), 2 * slow_mps, 1e-9);
  RobotParams differential = car;
  differential.kinematics = Kinematics::kDifferential;
  EXPECT_NEAR(joint_speed(differential), arc_limit_mps, 1e-9);
}

TEST(PathTest, DurationOfStraightLineIsTrapezoidal) {
  // 10 m at cruise 1 m/s, a = 0.5: ramps of 1 m take 2 s each, 8 m cruise take 8 s.
  const RobotParams robot = TestRobot();
  const std::vector<Segment> segs = {Segment::Line(SegmentType::kSwath, 1, {0, 0}, {10, 0})};
  const auto path = SamplePath(segs, robot, 0.1);
  EXPECT_NEAR(PathDuration(path, robot.max_accel_mps2), 12.0, 0.12);
  EXPECT_NEAR(PathDuration(path, robot.max_accel_mps2), 12.0, 1e-9);  // exact at samples
  // Short line: triangular profile, t = 2 sqrt(L / a).
  const std::vector<Segment> shorty = {Segment::Line(SegmentType::kSwath, 1, {0, 0}, {1.2, 0})};
  EXPECT_NEAR(PathDuration(SamplePath(shorty, robot, 0.1)), 2 * std::sqrt(1.2 / 0.5), 0.012);
}

TEST(PathTest, ArcLengthMonotoneAndTotal) {
  const auto segs = LineArcLine();
  const auto path = SamplePath(segs, TestRobot(), 0.07);
  for (size_t i = 1; i < path.size(); ++i) EXPECT_GT(path[i].s_m, path[i - 1].s_m);
  double total = 0;
  for (const auto& s : segs) total += s.length_m;
  EXPECT_NEAR(path.back().s_m, total, 1e-12);
  EXPECT_EQ(path.front().s_m, 0);
}

TEST(PathTest, ZeroLengthSegmentsAreHarmless) {
  std::vector<Segment> segs;
  segs.push_back(Segment::Line(SegmentType::kTransit, 0, {0, 0}, {0, 0}));
  segs.push_back(Segment::Line(SegmentType::kSwath, 1, {0, 0}, {3, 0}));
  segs.push_back(Segment::Arc(SegmentType::kTurn, 1, {3, 1}, 1, -M_PI / 2, 0));
  segs.push_back(Segment::Line(SegmentType::kTransit, 0, {3, 0}, {3, 0}));
  segs.push_back(Segment::Line(SegmentType::kSwath, 1, {3, 0}, {6, 0}));
  segs.push_back(Segment::Line(SegmentType::kTransit, 0, {6, 0}, {6, 0}));
  const auto path = SamplePath(segs, TestRobot(), 0.1);
  ASSERT_EQ(path.size(), 61u);
  EXPECT_EQ(path.front().position, Vec2(0, 0));
  EXPECT_EQ(path.back().position, Vec2(6, 0));
  for (const auto& p : path) {
    EXPECT_TRUE(std::isfinite(p.speed_mps));
    EXPECT_TRUE(std::isfinite(p.heading_rad));
    EXPECT_TRUE(std::isfinite(p.position.x()) && std::isfinite(p.position.y()));
  }
  EXPECT_NEAR(path[30].speed_mps, 1.0, 1e-12);  // the zero-length joint at x = 3 is no kink
  EXPECT_TRUE(SamplePath({}, TestRobot(), 0.1).empty());
  EXPECT_TRUE(SamplePath(segs, TestRobot(), 0).empty());
  EXPECT_EQ(SamplePath({segs[0]}, TestRobot(), 0.1).size(), 1u);
}

TEST(PathTest, RestToRestPieceHasFiniteDuration) {
  // Two kinks 0.05 m apart: the piece between them has both ends at rest.
  std::vector<Segment> segs;
  segs.push_back(Segment::Line(SegmentType::kTransit, 0, {0, 0}, {2, 0}));
  segs.push_back(Segment::Line(SegmentType::kTransit, 0, {2, 0}, {2, 0.05}));
  segs.push_back(Segment::Line(SegmentType::kTransit, 0, {2, 0.05}, {0, 0.05}));
  const auto path = SamplePath(segs, TestRobot(), 0.1);
  const double t = PathDuration(path, 0.5);
  EXPECT_TRUE(std::isfinite(t));
  EXPECT_NEAR(t, 2 * (2 * std::sqrt(2 / 0.5)) + 2 * std::sqrt(0.05 / 0.5), 1e-6);
}

// Each rule of ValidateSegments on one broken copy of LineArcLine(): the status, the message's
// "segment K: member ..." form, and the location (K, the member) that the mission codec turns
// into a JSON pointer.
TEST(ValidateSegmentsTest, EveryRuleNamesTheSegmentAndMember) {
  ASSERT_TRUE(ValidateSegments(LineArcLine(), 0.1, 1e7).ok());
  EXPECT_EQ(ValidateSegments({}, 0.1, 1e7).code(), StatusCode::kInvalidArgument);
  struct Case {
    const char* message;
    void (*spoil)(std::vector<Segment>&);
  };
  const Case cases[] = {
      {"segment 0: end is not finite", [](auto& s) { s[0].end.y() = NAN; }},
      {"segment 1: center is not finite", [](auto& s) { s[1].center.x() = INFINITY; }},
      {"segment 0: length_m must be finite", [](auto& s) { s[0].length_m = -1; }},
      {"segment 0: length_m does not match the distance", [](auto& s) { s[0].length_m = 4; }},
      {"segment 1: radius_m must be positive", [](auto& s) { s[1].radius_m = 0; }},
      {"segment 1: sweep_rad must be non-zero", [](auto& s) { s[1].sweep_rad = 7; }},
      {"segment 1: start is not on the arc's circle", [](auto& s) { s[1].radius_m = 0.4; }},
      {"segment 1: end does not match", [](auto& s) { s[1].sweep_rad = M_PI; }},
      {"segment 1: length_m does not match radius_m", [](auto& s) { s[1].length_m = 1; }},
      {"segment 2: start does not join",
       [](auto& s) {
         s[2] = Segment::Line(SegmentType::kSwath, 1, {6, 0}, {6, 5});
       }},
  };
  for (const Case& c : cases) {
    std::vector<Segment> segments = LineArcLine();
    c.spoil(segments);
    const Status status = ValidateSegments(segments, 0.1, 1e7);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_EQ(status.message().rfind(c.message, 0), 0u) << status.message();
    const ErrorLocation* where = status.location();
    ASSERT_NE(where, nullptr) << c.message;
    EXPECT_EQ(where->part, ErrorLocation::Part::kSegment);
    const std::string located =
        "segment " + std::to_string(where->index) + ": " + where->name + " " + where->detail;
    EXPECT_EQ(located, status.message());
  }
  // The sample count: about 5 + 0.47 + 5 m at 1 cm is 1,050 samples or so.
  const Status big = ValidateSegments(LineArcLine(), 0.01, 1000);
  EXPECT_EQ(big.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(big.message().rfind("the path they make has 1.0", 0), 0u) << big.message();
  EXPECT_EQ(big.location(), nullptr);
  EXPECT_TRUE(ValidateSegments(LineArcLine(), 0.01, 1100).ok());
}

}  // namespace
}  // namespace furrow
