#include "engine/plant.h"

#include <gtest/gtest.h>

#include <cmath>

namespace furrow {
namespace {

constexpr double kPeriod_s = 0.02;

Plant MakePlant(const PlantParams& params, int substeps = 4) {
  StatusOr<Plant> plant = Plant::Create(params, Pose2D{}, kPeriod_s, substeps);
  EXPECT_TRUE(plant.ok()) << plant.status().ToString();
  return *plant;
}

TEST(PlantTest, UnicycleMatchesTheClosedFormCircle) {
  PlantParams p;
  p.kind = PlantKind::kUnicycle;
  p.ideal_actuators = true;
  Plant plant = MakePlant(p);
  const double v = 0.2 * 3.0, w = 0.25 * 2.0;
  for (int i = 0; i < 150; ++i) plant.Step({0.2, 0.25});
  const double t = 150 * kPeriod_s;
  const Pose2D& pose = plant.state().pose;
  EXPECT_NEAR(pose.x_m, v / w * std::sin(w * t), 1e-9);
  EXPECT_NEAR(pose.y_m, v / w * (1 - std::cos(w * t)), 1e-9);
  EXPECT_NEAR(pose.theta_rad, w * t, 1e-9);
  EXPECT_NEAR(plant.state().odometer_m, v * t, 1e-9);
}

TEST(PlantTest, BicycleMatchesTheClosedFormCircle) {
  PlantParams p;
  p.ideal_actuators = true;
  Plant plant = MakePlant(p);
  const double v = 0.1 * 3.0, delta = 0.5 * 1.2;
  const double w = v * std::tan(delta) / p.wheelbase_m;
  for (int i = 0; i < 100; ++i) plant.Step({0.1, 0.5});
  const double t = 100 * kPeriod_s;
  const Pose2D& pose = plant.state().pose;
  EXPECT_NEAR(pose.x_m, v / w * std::sin(w * t), 1e-9);
  EXPECT_NEAR(pose.y_m, v / w * (1 - std::cos(w * t)), 1e-9);
  EXPECT_NEAR(plant.state().angular_speed_radps, w, 1e-12);
}

TEST(PlantTest, DriveFollowsTheLagAfterTheDeadTime) {
  PlantParams p;
  p.drive_accel_limit_mps2 = 1000;  // isolate the lag
  Plant plant = MakePlant(p);
  for (int k = 1; k <= 50; ++k) {
    plant.Step({0.2, 0});
    const double t = k * kPeriod_s;
    const double expected =
        t <= p.dead_time_s ? 0
                           : 0.6 * (1 - std::exp(-(t - p.dead_time_s) / p.drive_time_constant_s));
    ASSERT_NEAR(plant.state().wheel_speed_mps, expected, 1e-9) << t;
  }
}

TEST(PlantTest, RateLimitBoundsTheAcceleration) {
  PlantParams p;
  p.drive_time_constant_s = 0;
  p.dead_time_s = 0;
  Plant plant = MakePlant(p);
  for (int k = 1; k <= 10; ++k) {
    plant.Step({1, 0});
    EXPECT_NEAR(plant.state().wheel_speed_mps, p.drive_accel_limit_mps2 * k * kPeriod_s, 1e-9);
  }
}

TEST(PlantTest, SlipAndDriftMoveTheGroundTrack) {
  PlantParams p;
  p.ideal_actuators = true;
  p.slip_ratio = 0.1;
  p.drift_mps = Vec2(0, -0.02);
  Plant plant = MakePlant(p);
  for (int i = 0; i < 50; ++i) plant.Step({0.2, 0});
  EXPECT_NEAR(plant.state().pose.x_m, 0.9 * 0.6 * 1.0, 1e-9);
  EXPECT_NEAR(plant.state().pose.y_m, -0.02, 1e-9);
  EXPECT_NEAR(plant.state().wheel_speed_mps, 0.6, 1e-12);  // the encoder sees no slip
}

TEST(PlantTest, InverseIsTheSteadyState) {
  PlantParams p;
  p.ideal_actuators = true;
  Plant plant = MakePlant(p);
  const ActuatorCommand u = plant.Inverse({0.6, 0.5});
  for (int i = 0; i < 5; ++i) plant.Step(u);
  EXPECT_NEAR(plant.state().speed_mps, 0.6, 1e-12);
  EXPECT_NEAR(plant.state().angular_speed_radps, 0.5, 1e-12);
}

TEST(PlantTest, RejectsBadParameters) {
  PlantParams p;
  p.wheelbase_m = 0;
  EXPECT_FALSE(Plant::Create(p, Pose2D{}, kPeriod_s, 4).ok());
  EXPECT_FALSE(Plant::Create(PlantParams{}, Pose2D{}, 0, 4).ok());
  EXPECT_FALSE(Plant::Create(PlantParams{}, Pose2D{}, kPeriod_s, 0).ok());
  p = PlantParams{};
  p.slip_ratio = 1;
  EXPECT_FALSE(p.Validate().ok());
  EXPECT_TRUE(ParsePlantKind("unicycle").ok());
  EXPECT_FALSE(ParsePlantKind("tricycle").ok());
}

// Drives a plant open loop with a varying command for 60 s and returns its final state.
PlantState DriveOpenLoop(PlantKind kind, int substeps) {
  PlantParams p;
  p.kind = kind;
  Plant plant = MakePlant(p, substeps);
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kPeriod_s;
    plant.Step({k % 500 < 250 ? 0.2 : 0.1, 0.6 * std::sin(0.7 * t) * (k % 50 < 25 ? 1 : 0.5)});
  }
  return plant.state();
}

TEST(PlantTest, HalvingTheSubStepChangesTheTrajectoryByLessThanOnePercent) {
  for (PlantKind kind : {PlantKind::kUnicycle, PlantKind::kBicycle}) {
    const PlantState a = DriveOpenLoop(kind, 4);
    const PlantState b = DriveOpenLoop(kind, 8);
    EXPECT_NEAR(a.odometer_m, b.odometer_m, 0.01 * b.odometer_m);
    EXPECT_LT((a.pose.position() - b.pose.position()).norm(), 0.01 * b.odometer_m);
    EXPECT_NEAR(a.pose.theta_rad, b.pose.theta_rad, 0.01);
  }
}

TEST(NormalRngTest, IsDeterministicAndStandard) {
  NormalRng a(42), b(42), c(43);
  double sum = 0, sum2 = 0;
  bool differs = false;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.Next();
    ASSERT_EQ(x, b.Next());
    differs = differs || x != c.Next();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n, 0, 0.01);
  EXPECT_NEAR(sum2 / n, 1, 0.01);
}

TEST(PlantTest, MeasurementNoiseHasTheConfiguredSpread) {
  Plant plant = MakePlant(PlantParams{});
  NormalRng rng(7);
  SensorParams sensors;
  double sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) sum2 += std::pow(plant.Measure(sensors, rng).pose.x_m, 2);
  EXPECT_NEAR(std::sqrt(sum2 / n), sensors.position_sd_m, 0.0005);
}

}  // namespace
}  // namespace furrow
