// Dubins curves (engine/src/dubins.h): the closed-form words as the mission's segments, against
// OMPL's DubinsStateSpace (the reference) and closed forms.
#include "engine/src/dubins.h"

#include <gtest/gtest.h>
#include <ompl/base/spaces/DubinsStateSpace.h>

#include <cmath>
#include <random>

#include "engine/field_generators.h"

namespace furrow {
namespace {

// OMPL's length of the shortest Dubins curve.
double OmplLength(double radius_m, const Pose& from, const Pose& to) {
  const ompl::base::DubinsStateSpace space(radius_m);
  ompl::base::State* a = space.allocState();
  ompl::base::State* b = space.allocState();
  a->as<ompl::base::SE2StateSpace::StateType>()->setXY(from.position.x(), from.position.y());
  a->as<ompl::base::SE2StateSpace::StateType>()->setYaw(from.heading_rad);
  b->as<ompl::base::SE2StateSpace::StateType>()->setXY(to.position.x(), to.position.y());
  b->as<ompl::base::SE2StateSpace::StateType>()->setYaw(to.heading_rad);
  const double length = space.distance(a, b);
  space.freeState(a);
  space.freeState(b);
  return length;
}

double Length(const std::vector<Segment>& segments) {
  double sum = 0;
  for (const Segment& s : segments) sum += s.length_m;
  return sum;
}

// The curve starts at `from`, ends at `to`, each piece starts where the one before ends with
// its heading, and every arc has the radius.
void ExpectJoins(const std::vector<Segment>& segments, const Pose& from, const Pose& to,
                 double radius_m) {
  ASSERT_FALSE(segments.empty());
  EXPECT_LT((segments.front().start - from.position).norm(), 1e-9);
  EXPECT_NEAR(WrapAngle(segments.front().HeadingAt(0) - from.heading_rad), 0, 1e-9);
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    if (s.kind == SegmentKind::kArc) {
      EXPECT_NEAR(s.radius_m, radius_m, 1e-12);
    }
    if (i == 0) continue;
    const Segment& before = segments[i - 1];
    EXPECT_LT((s.start - before.end).norm(), 1e-9) << "piece " << i;
    EXPECT_NEAR(WrapAngle(s.HeadingAt(0) - before.HeadingAt(before.length_m)), 0, 1e-9);
  }
  const Segment& last = segments.back();
  EXPECT_LT((last.end - to.position).norm(), 1e-6);
  EXPECT_NEAR(WrapAngle(last.HeadingAt(last.length_m) - to.heading_rad), 0, 1e-6);
}

TEST(DubinsTest, ClosedFormsOfSimpleJoins) {
  const double r = 0.15;
  const DubinsCurves curves(r);
  // Straight ahead: one line.
  const std::vector<Segment> line =
      curves.Shortest({{0, 0}, 0}, {{2, 0}, 0}, SegmentType::kTransit, 1);
  ASSERT_EQ(line.size(), 1u);
  EXPECT_EQ(line[0].kind, SegmentKind::kLine);
  EXPECT_NEAR(line[0].length_m, 2, 1e-12);
  // A U-turn to the next row 2r away: the semicircle, pi r.
  const Pose row_end{{0, 0}, 0}, next_row{{0, 2 * r}, M_PI};
  const std::vector<Segment> u = curves.Shortest(row_end, next_row, SegmentType::kTransit, 1);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_NEAR(u[0].sweep_rad, M_PI, 1e-9);
  EXPECT_NEAR(Length(u), M_PI * r, 1e-9);
  // Coincident poses: one empty word, no loop.
  const std::vector<std::vector<Segment>> none =
      curves.Words(row_end, row_end, SegmentType::kTransit, 1);
  ASSERT_FALSE(none.empty());
  EXPECT_TRUE(none.front().empty());
  // LSL: a quarter circle left, a line of length b, a quarter circle left, to the row 2r + b
  // away: pi r + b.
  const double b = 1.0;
  const Pose corner_to{{0, 2 * r + b}, M_PI};
  const std::vector<Segment> lsl = curves.Shortest(row_end, corner_to, SegmentType::kTransit, 1);
  ASSERT_EQ(lsl.size(), 3u);
  EXPECT_NEAR(lsl[0].sweep_rad, M_PI / 2, 1e-9);
  EXPECT_NEAR(lsl[1].length_m, b, 1e-9);
  const double expected = M_PI * r + b;
  EXPECT_NEAR(Length(lsl), expected, 1e-9);
  EXPECT_NEAR(OmplLength(r, row_end, corner_to), expected, 1e-9);
  ExpectJoins(lsl, row_end, corner_to, r);
}

TEST(DubinsTest, ClosedFormWordsAgreeWithOmpl) {
  // Random poses (seeded): the shortest closed-form word has OMPL's length, and every word
  // joins the two poses.
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 500; ++trial) {
    SCOPED_TRACE(trial);
    const double r = testing::Uniform(rng, 0.1, 3);
    const DubinsCurves curves(r);
    const Pose from{{testing::Uniform(rng, -5, 5), testing::Uniform(rng, -5, 5)},
                    testing::Uniform(rng, -M_PI, M_PI)};
    const Pose to{{testing::Uniform(rng, -5, 5), testing::Uniform(rng, -5, 5)},
                  testing::Uniform(rng, -M_PI, M_PI)};
    const double ompl_m = OmplLength(r, from, to);
    const std::vector<std::vector<Segment>> words =
        curves.Words(from, to, SegmentType::kTransit, 0);
    ASSERT_GE(words.size(), 4u);  // the four CSC words exist when the poses are far apart
    EXPECT_NEAR(Length(words.front()), ompl_m, 1e-9 * (1 + ompl_m));
    for (size_t k = 0; k < words.size(); ++k) {
      ExpectJoins(words[k], from, to, r);
      if (k > 0) {
        EXPECT_GE(Length(words[k]), Length(words[k - 1]));
      }
    }
  }
}

}  // namespace
}  // namespace furrow
