#include "sim_backend.h"

#include <algorithm>
#include <utility>

#include "engine/tracker.h"

namespace furrow::agent {

StatusOr<std::unique_ptr<SimBackend>> SimBackend::Create(const SimulationConfig& config,
                                                         std::optional<PlantKind> fixed_plant) {
  std::unique_ptr<SimBackend> backend(new SimBackend(config, fixed_plant));
  if (Status s = backend->Reset(config.plant, Pose2D{}); !s.ok()) return s;
  return backend;
}

Status SimBackend::Reset(const PlantParams& params, const Pose2D& start) {
  PlantParams plant_params = params;
  plant_params.ideal_actuators =
      plant_params.ideal_actuators || config_.controller.loop == LoopKind::kIdeal;
  StatusOr<Plant> plant = Plant::Create(plant_params, start, config_.period_s, config_.substeps);
  if (!plant.ok()) return plant.status();
  plant_.emplace(std::move(*plant));
  rng_ = NormalRng(config_.seed);
  drive_loop_ = MakeVelocityLoop(config_);
  steer_loop_ = MakeVelocityLoop(config_);
  plant_kind_ = plant_params.kind;
  steering_sense_ = SteeringSense(plant_params.kind);
  engaged_ = false;
  u_ = {};
  Measure();
  return Status::Ok();
}

Status SimBackend::BeginMission(const Mission& mission, double start_s_m) {
  if (mission.path.size() < 2) return Status::InvalidArgument("mission has no sampled path");
  const PathPoint start = PathCursor(mission.path).At(start_s_m, 0);
  PlantParams params = config_.plant;
  params.kind = fixed_plant_.value_or(PlantForRobot(mission.params.robot));
  params.wheelbase_m = mission.params.robot.wheelbase_m;
  if (Status s =
          Reset(params, Pose2D{start.position.x(), start.position.y(), start.body_heading_rad()});
      !s.ok()) {
    return s;
  }
  steering_sense_ = SteeringSense(params.kind, start.reverse);
  return Status::Ok();
}

void SimBackend::SendVelocity(const VelocityCommand& command) {
  if (!drive_loop_) {  // LoopKind::kIdeal
    u_ = plant_->Inverse(command);
    return;
  }
  const Measurement& measured = reading_->measured;
  const double e_drive = (command.speed_mps - measured.speed_mps) / config_.speed_scale_mps;
  const double e_steer = steering_sense_.Update(command.speed_mps) *
                         (command.angular_speed_radps - measured.angular_speed_radps) /
                         config_.turn_scale_radps;
  if (!engaged_) {
    // Bumpless start from the actuators' resting signals, as Simulate() does.
    drive_loop_->Reset(0, e_drive);
    steer_loop_->Reset(0, e_steer);
    engaged_ = true;
  }
  u_.drive = drive_loop_->Update(e_drive);
  u_.steer = steer_loop_->Update(e_steer);
  if (config_.controller.loop == LoopKind::kFeedforwardPi) {
    // The loops only trim the kinematic inverse.
    const ActuatorCommand ff = plant_->Inverse(command);
    u_.drive = std::clamp(ff.drive + u_.drive, -1.0, 1.0);
    u_.steer = std::clamp(ff.steer + u_.steer, -1.0, 1.0);
  }
}

void SimBackend::Stop() {
  u_ = {};
  engaged_ = false;
}

void SimBackend::Advance() {
  plant_->Step(u_);
  time_s_ += config_.period_s;
  Measure();
}

void SimBackend::Measure() {
  const PlantState& state = plant_->state();
  PoseReading reading;
  reading.measured = plant_->Measure(config_.sensors, rng_);
  reading.true_pose = state.pose;
  reading.true_speed_mps = state.speed_mps;
  reading.stamp_s = time_s_;
  reading_ = reading;
}

}  // namespace furrow::agent
