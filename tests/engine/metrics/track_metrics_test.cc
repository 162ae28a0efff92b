#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "engine/field_generators.h"
#include "engine/metrics.h"
#include "engine/planner.h"
#include "engine/simulation.h"
#include "engine/tracker.h"

namespace furrow {
namespace {

// Three swaths joined by semicircle turns, then a transit with a right-angle corner (a stop
// where the robot turns toward the next piece) and a last swath.
Mission SmallMission() {
  std::vector<Segment> segments;
  for (int i = 0; i < 3; ++i) {
    const double y = 0.3 * i;
    const bool east = i % 2 == 0;
    const Vec2 a(east ? 0 : 4, y), b(east ? 4 : 0, y);
    segments.push_back(Segment::Line(SegmentType::kSwath, 1, a, b));
    if (i == 2) break;
    segments.push_back(Segment::Arc(SegmentType::kTurn, 1, Vec2(b.x(), y + 0.15), 0.15, -M_PI / 2,
                                    east ? M_PI : -M_PI));
  }
  segments.push_back(Segment::Line(SegmentType::kTransit, 0, Vec2(4, 0.6), Vec2(4, 2)));
  segments.push_back(Segment::Line(SegmentType::kSwath, 2, Vec2(4, 2), Vec2(1, 2)));
  return MissionFromSegments(std::move(segments));
}

std::vector<TrackedPose> TrackOf(const SimulationResult& run) {
  std::vector<TrackedPose> track;
  for (const SimSample& s : run.samples)
    track.push_back({s.t_s, s.pose, s.speed_mps, std::nullopt});
  return track;
}

// The track furrow-agent reports: each pose with its tracker's reference arc length.
std::vector<TrackedPose> TrackWithPathPositionsOf(const SimulationResult& run) {
  std::vector<TrackedPose> track;
  for (const SimSample& s : run.samples) track.push_back({s.t_s, s.pose, s.speed_mps, s.ref_s_m});
  return track;
}

void ExpectStatsNear(const ErrorStats& a, const ErrorStats& b, double tolerance, const char* what) {
  EXPECT_EQ(a.count, b.count) << what;
  EXPECT_NEAR(a.rms, b.rms, tolerance) << what;
  EXPECT_NEAR(a.p95, b.p95, tolerance) << what;
  EXPECT_NEAR(a.max, b.max, tolerance) << what;
}

struct RunCase {
  PlantKind plant;
  const char* controller;
};

StatusOr<SimulationResult> SimulateCase(const Mission& mission, const RunCase& c,
                                        bool sensor_noise) {
  SimulationConfig config;
  config.plant.kind = c.plant;
  StatusOr<ControllerSpec> spec = ParseController(c.controller);
  EXPECT_TRUE(spec.ok());
  config.controller = *spec;
  if (!sensor_noise) config.sensors = SensorParams{0, 0, 0, 0};
  config.start_offset = Pose2D{0, 0.05, 0.05};
  return Simulate(mission, config);
}

class TrackMetricsVsSimulation : public ::testing::TestWithParam<RunCase> {};

// Without sensor noise the true poses of a simulated run give the run's own metrics: the errors
// are taken against the same closest path points and stops are passed at the same poses (the
// window is centred on the previous pose's closest point rather than on the controller's
// reference, which lands on the same point), so the statistics agree to rounding. Lengths
// differ by the chords of 20 ms steps against the plant's integrated odometer (< 2e-4
// relative here).
TEST_P(TrackMetricsVsSimulation, ReproducesComputeMetricsWithoutSensorNoise) {
  const Mission mission = SmallMission();
  StatusOr<SimulationResult> run = SimulateCase(mission, GetParam(), false);
  ASSERT_TRUE(run.ok()) << run.status().message();
  ASSERT_EQ(run->outcome, RunOutcome::kReachedEnd);
  const RunMetrics expected = ComputeMetrics(mission, *run);
  const RunMetrics got = MetricsFromTrack(mission, TrackOf(*run));

  EXPECT_EQ(got.outcome, RunOutcome::kReachedEnd);
  EXPECT_DOUBLE_EQ(got.planned_length_m, expected.planned_length_m);
  EXPECT_NEAR(got.tracked_length_m, expected.tracked_length_m, 5e-4 * expected.tracked_length_m);
  EXPECT_DOUBLE_EQ(got.run_time_s, expected.run_time_s);
  ExpectStatsNear(got.lateral, expected.lateral, 1e-9, "lateral");
  ExpectStatsNear(got.lateral_straights, expected.lateral_straights, 1e-9, "lateral straights");
  ExpectStatsNear(got.lateral_turns, expected.lateral_turns, 1e-9, "lateral turns");
  ExpectStatsNear(got.heading, expected.heading, 1e-9, "heading");
  ExpectStatsNear(got.heading_straights, expected.heading_straights, 1e-9, "heading straights");
  ExpectStatsNear(got.heading_turns, expected.heading_turns, 1e-9, "heading turns");
  ASSERT_EQ(got.settling_distances_m.size(), expected.settling_distances_m.size());
  EXPECT_NEAR(got.max_settling_m, expected.max_settling_m, 1e-2);
  EXPECT_EQ(got.actuator_saturation_share, 0);
  EXPECT_EQ(got.law_saturation_share, 0);
}

// With sensor noise the simulated robot passes a stop when its MEASURED position reaches it,
// a few centimetres from where its true position is; the track only has the true poses. The
// few poses around each stop are then measured against the other side of the corner (lateral
// error = the distance short of the stop) and the turn in place starts a pose or two apart, so
// sample counts differ by under 2 % and the statistics by under 10 %; away from the stops
// everything agrees.
TEST_P(TrackMetricsVsSimulation, StaysCloseToComputeMetricsWithSensorNoise) {
  const Mission mission = SmallMission();
  StatusOr<SimulationResult> run = SimulateCase(mission, GetParam(), true);
  ASSERT_TRUE(run.ok()) << run.status().message();
  ASSERT_EQ(run->outcome, RunOutcome::kReachedEnd);
  const RunMetrics expected = ComputeMetrics(mission, *run);
  const RunMetrics got = MetricsFromTrack(mission, TrackOf(*run));
  EXPECT_EQ(got.outcome, RunOutcome::kReachedEnd);
  EXPECT_NEAR(got.tracked_length_m, expected.tracked_length_m, 5e-4 * expected.tracked_length_m);
  EXPECT_DOUBLE_EQ(got.run_time_s, expected.run_time_s);
  const std::pair<const char*, std::pair<ErrorStats, ErrorStats>> stats[] = {
      {"lateral", {got.lateral, expected.lateral}},
      {"lateral straights", {got.lateral_straights, expected.lateral_straights}},
      {"lateral turns", {got.lateral_turns, expected.lateral_turns}},
      {"heading", {got.heading, expected.heading}},
      {"heading straights", {got.heading_straights, expected.heading_straights}},
      {"heading turns", {got.heading_turns, expected.heading_turns}}};
  for (const auto& [what, pair] : stats) {
    const auto& [a, b] = pair;
    EXPECT_NEAR(a.count, b.count, 0.02 * b.count) << what;
    EXPECT_NEAR(a.rms, b.rms, 0.1 * b.rms) << what;
    EXPECT_NEAR(a.p95, b.p95, 0.1 * b.p95) << what;
    EXPECT_NEAR(a.max, b.max, 0.1 * b.max) << what;
  }
}

// With the tracker's reference arc length beside each pose, the errors are taken against the
// same path points as the run's own even with sensor noise: the reference says on which side
// of a stop the robot is, which its true position alone does not.
TEST_P(TrackMetricsVsSimulation, ReproducesComputeMetricsWithSensorNoiseGivenPathPositions) {
  const Mission mission = SmallMission();
  StatusOr<SimulationResult> run = SimulateCase(mission, GetParam(), true);
  ASSERT_TRUE(run.ok()) << run.status().message();
  ASSERT_EQ(run->outcome, RunOutcome::kReachedEnd);
  const RunMetrics expected = ComputeMetrics(mission, *run);
  const RunMetrics got = MetricsFromTrack(mission, TrackWithPathPositionsOf(*run));
  EXPECT_EQ(got.outcome, RunOutcome::kReachedEnd);
  ExpectStatsNear(got.lateral, expected.lateral, 1e-9, "lateral");
  ExpectStatsNear(got.lateral_straights, expected.lateral_straights, 1e-9, "lateral straights");
  ExpectStatsNear(got.lateral_turns, expected.lateral_turns, 1e-9, "lateral turns");
  EXPECT_EQ(got.settling_distances_m.size(), expected.settling_distances_m.size());
  // Heading statistics leave out the turn in place after a stop, which the run ends by its
  // measured heading and the track by its true one: a pose or two apart at each stop.
  EXPECT_NEAR(got.heading.count, expected.heading.count, 2);
}

INSTANTIATE_TEST_SUITE_P(Runs, TrackMetricsVsSimulation,
                         ::testing::Values(RunCase{PlantKind::kUnicycle, "improved-pid"},
                                           RunCase{PlantKind::kUnicycle, "ideal"},
                                           RunCase{PlantKind::kBicycle, "tuned-law+ff-pi"},
                                           RunCase{PlantKind::kBicycle, "stanley"}));

// The planned path itself, shifted 5 cm to the left of the direction of travel.
std::vector<TrackedPose> OffsetTrack(const Mission& mission, double offset_m, size_t count) {
  std::vector<TrackedPose> track;
  for (size_t i = 0; i < count; ++i) {
    const PathSample& s = mission.path[i];
    const Vec2 p = s.position + Rotate(Vec2(0, offset_m), s.heading_rad);
    track.push_back({0.1 * i, Pose2D{p.x(), p.y(), s.heading_rad}, s.speed_mps, std::nullopt});
  }
  return track;
}

TEST(MetricsFromTrackTest, LateralOffsetGivesItsRms) {
  const Mission mission = SmallMission();
  const RunMetrics m = MetricsFromTrack(mission, OffsetTrack(mission, 0.05, mission.path.size()));
  EXPECT_EQ(m.outcome, RunOutcome::kReachedEnd);
  // On straights the offset is exact, except at the two corners, where the pose shifted off
  // the incoming piece lies on the outgoing one; on the turns the chord polyline of the samples
  // bends inward by at most r (1 - cos(step / 2r)) ~ 8 mm.
  EXPECT_NEAR(m.lateral_straights.p95, 0.05, 1e-9);
  EXPECT_NEAR(m.lateral_straights.max, 0.05, 1e-9);
  EXPECT_NEAR(m.lateral_straights.rms, 0.05, 1e-3);
  EXPECT_NEAR(m.lateral.rms, 0.05, 0.005);
  EXPECT_GT(m.lateral_turns.count, 0);
  EXPECT_NEAR(m.heading_straights.max, 0, 1e-9);
  EXPECT_NEAR(m.run_time_s, 0.1 * (mission.path.size() - 1), 1e-9);
}

TEST(MetricsFromTrackTest, EmptyTrackGivesZeros) {
  const Mission mission = SmallMission();
  const RunMetrics m = MetricsFromTrack(mission, {});
  EXPECT_EQ(m.outcome, RunOutcome::kIncomplete);
  EXPECT_DOUBLE_EQ(m.planned_length_m, mission.path.back().s_m);
  EXPECT_EQ(m.tracked_length_m, 0);
  EXPECT_EQ(m.run_time_s, 0);
  EXPECT_EQ(m.lateral.count, 0);
  EXPECT_EQ(m.lateral.rms, 0);
  EXPECT_EQ(m.heading.max, 0);
  EXPECT_TRUE(m.settling_distances_m.empty());
  // A mission without a sampled path cannot be measured against either.
  EXPECT_EQ(MetricsFromTrack(Mission{}, OffsetTrack(mission, 0, 10)).lateral.count, 0);
}

TEST(MetricsFromTrackTest, TrackStoppingHalfwayIsIncomplete) {
  const Mission mission = SmallMission();
  const size_t half = mission.path.size() / 2;
  const RunMetrics m = MetricsFromTrack(mission, OffsetTrack(mission, 0, half));
  EXPECT_EQ(m.outcome, RunOutcome::kIncomplete);
  double chords_m = 0;
  for (size_t i = 1; i < half; ++i) {
    chords_m += (mission.path[i].position - mission.path[i - 1].position).norm();
  }
  EXPECT_NEAR(m.tracked_length_m, chords_m, 1e-9);
  EXPECT_EQ(m.lateral.count, static_cast<int>(half));
  EXPECT_NEAR(m.lateral.max, 0, 1e-9);
}

TEST(MetricsFromTrackTest, SkipsNonFinitePoses) {
  const Mission mission = SmallMission();
  std::vector<TrackedPose> track = OffsetTrack(mission, 0, mission.path.size());
  track[5].pose.x_m = std::nan("");
  const RunMetrics m = MetricsFromTrack(mission, track);
  EXPECT_EQ(m.lateral.count, static_cast<int>(track.size()) - 1);
  EXPECT_EQ(m.outcome, RunOutcome::kReachedEnd);
  EXPECT_TRUE(std::isfinite(m.lateral.rms));
}

// A row, a turn, a row back, then a transit that turns at two corners (stops) and runs back
// 1 m beside the first row: the path passes close to itself.
Mission TransitBesideFirstRow() {
  return MissionFromSegments(
      {Segment::Line(SegmentType::kSwath, 1, Vec2(0, 0), Vec2(20, 0)),
       Segment::Arc(SegmentType::kTurn, 1, Vec2(20, 1.5), 1.5, -M_PI / 2, M_PI),
       Segment::Line(SegmentType::kSwath, 1, Vec2(20, 3), Vec2(0, 3)),
       Segment::Line(SegmentType::kTransit, 0, Vec2(0, 3), Vec2(0, 1)),
       Segment::Line(SegmentType::kTransit, 0, Vec2(0, 1), Vec2(20, 1))});
}

// The path's own samples as poses, 0.1 s apart, without those whose arc length is in
// [gap_from_m, gap_to_m): samples lost in a telemetry gap.
std::vector<TrackedPose> PathTrackWithGap(const Mission& mission, double gap_from_m,
                                          double gap_to_m, bool with_path_positions) {
  std::vector<TrackedPose> track;
  for (size_t i = 0; i < mission.path.size(); ++i) {
    const PathSample& s = mission.path[i];
    if (s.s_m >= gap_from_m && s.s_m < gap_to_m) continue;
    track.push_back({0.1 * i, Pose2D{s.position.x(), s.position.y(), s.heading_rad}, 0.5,
                     with_path_positions ? std::optional<double>(s.s_m) : std::nullopt});
  }
  return track;
}

// A gap from the middle of the second row to the middle of the transit beside the first: the
// first pose after it is 2 m from the second row and 1 m from the first. Searched from the
// last pose before the gap, its closest point lies on the second row (the search may not cross
// the corners it has not seen the robot reach), and from there the poses along the transit
// are attached to the rows beside it. Their reported arc lengths put them on the transit.
TEST(MetricsFromTrackTest, PathPositionsKeepPosesOnTheirPieceAcrossAGap) {
  const Mission mission = TransitBesideFirstRow();
  const double second_row_mid_m = 20 + 1.5 * M_PI + 10,
               transit_mid_m = second_row_mid_m + 10 + 2 + 10;
  const RunMetrics m =
      MetricsFromTrack(mission, PathTrackWithGap(mission, second_row_mid_m, transit_mid_m, true));
  EXPECT_EQ(m.outcome, RunOutcome::kReachedEnd);
  EXPECT_LT(m.lateral.max, 1e-9);
  EXPECT_LT(m.heading_straights.max, 1e-9);
  // Without them, the same track loses the path: what today's stored rows without arc length
  // still get.
  const RunMetrics lost =
      MetricsFromTrack(mission, PathTrackWithGap(mission, second_row_mid_m, transit_mid_m, false));
  EXPECT_EQ(lost.outcome, RunOutcome::kIncomplete);
  EXPECT_GT(lost.lateral.max, 0.9);
}

// A long mission as furrow-agent reports it: the farm field (about 7.5 ha, a pond, a pole)
// with a 3 m drill, several hours simulated, telemetry at 10 Hz with 10 s lost every 5 min.
// The report from those samples equals the run's own metrics over the same samples.
TEST(MetricsFromTrackTest, LongMissionWithTelemetryGapsMatchesTheSimulation) {
  const PlanParams params = testing::DrillParams();
  StatusOr<Mission> mission = Plan(testing::FarmField(), params);
  ASSERT_TRUE(mission.ok()) << mission.status().message();
  SimulationConfig config = ConfigForRobot(SimulationConfig{}, params.robot);
  config.controller = *ParseController("tuned-law+ff-pi");
  config.period_s = 0.1;  // the agent's default telemetry rate, one sample per period
  StatusOr<SimulationResult> run = Simulate(*mission, config);
  ASSERT_TRUE(run.ok()) << run.status().message();
  ASSERT_EQ(run->outcome, RunOutcome::kReachedEnd);
  ASSERT_GT(run->run_time_s, 4 * 3600);

  constexpr size_t kKeptSamples = 2900, kLostSamples = 100;
  SimulationResult kept = *run;
  kept.samples.clear();
  for (size_t i = 0; i < run->samples.size(); ++i) {
    if (i % (kKeptSamples + kLostSamples) < kKeptSamples || i + 1 == run->samples.size()) {
      kept.samples.push_back(run->samples[i]);
    }
  }
  const RunMetrics expected = ComputeMetrics(*mission, kept);
  const RunMetrics got = MetricsFromTrack(*mission, TrackWithPathPositionsOf(kept));
  EXPECT_EQ(got.outcome, RunOutcome::kReachedEnd);
  const std::pair<const char*, std::pair<ErrorStats, ErrorStats>> stats[] = {
      {"lateral", {got.lateral, expected.lateral}},
      {"lateral straights", {got.lateral_straights, expected.lateral_straights}},
      {"lateral turns", {got.lateral_turns, expected.lateral_turns}}};
  for (const auto& [what, pair] : stats) {
    const auto& [a, b] = pair;
    EXPECT_EQ(a.count, b.count) << what;
    EXPECT_NEAR(a.rms, b.rms, 1e-3) << what;
    EXPECT_NEAR(a.max, b.max, 1e-3) << what;
  }
  EXPECT_EQ(got.settling_distances_m.size(), expected.settling_distances_m.size());
}

}  // namespace
}  // namespace furrow
