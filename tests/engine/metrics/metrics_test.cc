#include "engine/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace furrow {
namespace {

TEST(SummarizeErrorsTest, RmsPercentileAndMaxOfAbsoluteValues) {
  std::vector<double> values;
  for (int i = 1; i <= 100; ++i) values.push_back(i % 2 ? -0.01 * i : 0.01 * i);
  const ErrorStats s = SummarizeErrors(values);
  EXPECT_EQ(s.count, 100);
  EXPECT_DOUBLE_EQ(s.max, 1.0);
  EXPECT_DOUBLE_EQ(s.p95, 0.95);
  double sum2 = 0;
  for (int i = 1; i <= 100; ++i) sum2 += 0.0001 * i * i;
  EXPECT_NEAR(s.rms, std::sqrt(sum2 / 100), 1e-12);
  std::vector<double> empty;
  EXPECT_EQ(SummarizeErrors(empty).count, 0);
}

TEST(ComputeMetricsTest, SplitsStraightsFromTurnsAndMeasuresSettling) {
  Mission mission;
  mission.segments = {Segment::Line(SegmentType::kSwath, 1, Vec2(0, 0), Vec2(1, 0)),
                      Segment::Arc(SegmentType::kTurn, 1, Vec2(1, 0.15), 0.15, -M_PI / 2, M_PI),
                      Segment::Line(SegmentType::kSwath, 1, Vec2(1, 0.3), Vec2(0, 0.3))};
  mission.path.resize(2);
  mission.path.back().s_m = 2.47;
  SimulationResult run;
  run.tracked_length_m = 2.5;
  run.run_time_s = 10;
  // Samples: 2 on the first swath, 2 on the turn, then 4 on the last swath, whose error
  // drops below 5 cm after 0.3 m.
  const int segment[] = {0, 0, 1, 1, 2, 2, 2, 2};
  const double error[] = {0.01, -0.01, 0.08, -0.06, 0.07, 0.06, 0.02, 0.01};
  for (int i = 0; i < 8; ++i) {
    SimSample s;
    s.segment = segment[i];
    s.lateral_error_m = error[i];
    s.odometer_m = 0.1 * i;
    s.actuator_saturated = i == 3;
    run.samples.push_back(s);
  }
  const RunMetrics m = ComputeMetrics(mission, run);
  EXPECT_EQ(m.lateral_straights.count, 6);
  EXPECT_EQ(m.lateral_turns.count, 2);
  EXPECT_DOUBLE_EQ(m.lateral_turns.max, 0.08);
  EXPECT_DOUBLE_EQ(m.lateral_straights.max, 0.07);
  ASSERT_EQ(m.settling_distances_m.size(), 1u);
  EXPECT_NEAR(m.settling_distances_m[0], 0.1, 1e-12);  // exit at 0.4 m, last violation 0.5 m
  EXPECT_DOUBLE_EQ(m.actuator_saturation_share, 1.0 / 8);
  EXPECT_DOUBLE_EQ(m.planned_length_m, 2.47);
  EXPECT_DOUBLE_EQ(m.tracked_length_m, 2.5);
}

}  // namespace
}  // namespace furrow
