// SimBackend: the engine's simulated robot behind RobotBackend — the plant, sensor and inner
// velocity-loop models `furrow simulate` uses, from one SimulationConfig.
//
// Contract: Create() fails with kInvalidArgument on a bad plant, period or sub-step count. The
// robot starts at rest at the origin. BeginMission() puts it at rest on the mission's path at
// the start arc length (clamped to the path) with the mission robot's wheelbase (and its plant,
// unless Create() fixed one), restarts the
// sensor noise from config.seed and the inner loops from scratch, so that a mission driven without
// pauses reproduces furrow::Simulate(mission, ConfigForRobot(config, robot)) sample for sample.
// SendVelocity() runs the inner loops (or the kinematic inverse for LoopKind::kIdeal) on the
// current measurement; Advance() steps the plant by config.period_s and takes the next measurement.
#pragma once

#include <memory>
#include <optional>

#include "backend.h"
#include "engine/plant.h"
#include "engine/simulation.h"

namespace furrow::agent {

class SimBackend : public RobotBackend {
 public:
  // `fixed_plant`: the plant for every mission; none: each mission's robot's (PlantForRobot),
  // config.plant.kind until the first mission.
  static StatusOr<std::unique_ptr<SimBackend>> Create(
      const SimulationConfig& config, std::optional<PlantKind> fixed_plant = std::nullopt);

  Status BeginMission(const Mission& mission, double start_s_m) override;
  void SendVelocity(const VelocityCommand& command) override;
  void Stop() override;
  void Advance() override;
  std::optional<PoseReading> LatestPose() const override { return reading_; }
  double now_s() const override { return time_s_; }
  bool simulated() const override { return true; }

  const PlantState& plant_state() const { return plant_->state(); }
  PlantKind plant_kind() const { return plant_kind_; }

 private:
  SimBackend(const SimulationConfig& config, std::optional<PlantKind> fixed_plant)
      : config_(config), fixed_plant_(fixed_plant), rng_(config.seed) {}
  Status Reset(const PlantParams& params, const Pose2D& start);
  void Measure();

  SimulationConfig config_;
  std::optional<PlantKind> fixed_plant_;
  PlantKind plant_kind_ = PlantKind::kBicycle;  // the plant's, set by Reset()
  std::optional<Plant> plant_;
  NormalRng rng_;
  std::unique_ptr<VelocityLoop> drive_loop_, steer_loop_;
  SteeringSense steering_sense_{PlantKind::kBicycle};  // the plant's, set by Reset()
  bool engaged_ = false;                               // the loops have had their bumpless start
  ActuatorCommand u_;
  std::optional<PoseReading> reading_;
  double time_s_ = 0;  // the backend's clock: total simulated time, across missions
};

}  // namespace furrow::agent
