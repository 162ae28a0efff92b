// Shared by the in-process agent tests: a recording RobotLink standing in for the network, a
// sim backend whose pose can be frozen, a small planned mission, orders and commands for it,
// and a harness that ticks an agent with a wall clock of one control period per tick.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agent.h"
#include "engine/field_generators.h"
#include "engine/planner.h"
#include "sim_backend.h"

namespace furrow::agent::testing_support {

// Records what the agent publishes; the link state is set by the test.
class RecordingLink : public fleet::RobotLink {
 public:
  Status PublishState(const fleet::RobotState& state) override {
    states.push_back(state);
    return Status::Ok();
  }
  Status SendTelemetry(int64_t mission_id, int64_t run_id,
                       std::vector<fleet::TelemetrySample> samples) override {
    batches.push_back({config_robot, mission_id, run_id, std::move(samples)});
    return Status::Ok();
  }
  bool link_up() const override { return lost_s == 0; }
  double seconds_since_link_up() const override { return lost_s; }
  std::size_t unacked_samples() const override { return 0; }
  int64_t dropped_samples() const override { return 0; }

  std::vector<fleet::TelemetrySample> AllSamples() const {
    std::vector<fleet::TelemetrySample> all;
    for (const auto& b : batches) all.insert(all.end(), b.samples.begin(), b.samples.end());
    return all;
  }

  std::string config_robot = "r1";
  std::vector<fleet::RobotState> states;
  std::vector<fleet::TelemetryBatch> batches;
  double lost_s = 0;
};

// A real sim backend whose pose can be frozen, as a base whose odometry stops, and which shows
// the test each mission it begins (a refusal from on_begin_mission is the backend's).
class FreezableBackend : public RobotBackend {
 public:
  explicit FreezableBackend(std::unique_ptr<SimBackend> sim) : sim_(std::move(sim)) {}
  Status BeginMission(const Mission& m, double start_s_m) override {
    if (on_begin_mission) {
      if (Status s = on_begin_mission(m); !s.ok()) return s;
    }
    return sim_->BeginMission(m, start_s_m);
  }
  void SendVelocity(const VelocityCommand& c) override { sim_->SendVelocity(c); }
  void Stop() override { sim_->Stop(); }
  void Advance() override {
    sim_->Advance();
    if (!frozen) pose_ = sim_->LatestPose();
  }
  std::optional<PoseReading> LatestPose() const override {
    return frozen ? pose_ : sim_->LatestPose();
  }
  double now_s() const override { return sim_->now_s(); }
  bool simulated() const override { return true; }
  SimBackend& sim() { return *sim_; }

  bool frozen = false;
  std::function<Status(const Mission&)> on_begin_mission;

 private:
  std::unique_ptr<SimBackend> sim_;
  std::optional<PoseReading> pose_;
};

inline Mission SmallMission() {
  PlanParams params;
  params.order = CellOrderMethod::kPaper;
  params.measure_coverage = false;
  params.swath_width_m = 0.5;
  StatusOr<Mission> mission =
      Plan(Field{"small", ::furrow::testing::Rect(0, 0, 3, 1.5), {}}, params);
  EXPECT_TRUE(mission.ok()) << mission.status().message();
  return *mission;
}

// The run id of an order for `mission_id`: another number, so that a mix-up shows.
inline int64_t RunFor(int64_t mission_id) {
  return 100 + mission_id;
}

inline fleet::MissionOrder OrderFor(const Mission& mission, int64_t mission_id,
                                    uint32_t dispatch_id) {
  fleet::MissionOrder order;
  order.robot_id = "r1";
  order.mission_id = mission_id;
  order.run_id = RunFor(mission_id);
  order.dispatch_id = dispatch_id;
  order.segments = mission.segments;
  order.robot = mission.params.robot;
  order.sample_step_m = mission.params.sample_step_m;
  return order;
}

inline fleet::Command CommandFor(fleet::CommandKind kind, int64_t mission_id, uint32_t command_id) {
  fleet::Command command;
  command.robot_id = "r1";
  command.mission_id = mission_id;
  command.command_id = command_id;
  command.kind = kind;
  return command;
}

inline AgentConfig Config() {
  AgentConfig config;
  config.robot_id = "r1";
  config.fixed_plant = config.control.plant.kind = PlantKind::kUnicycle;
  return config;
}

inline std::unique_ptr<FreezableBackend> MakeBackend(const AgentConfig& config) {
  StatusOr<std::unique_ptr<SimBackend>> sim =
      SimBackend::Create(config.control, config.fixed_plant);
  EXPECT_TRUE(sim.ok());
  return std::make_unique<FreezableBackend>(std::move(*sim));
}

// Runs the agent with a wall clock that advances one control period per tick (time scale 1).
struct Harness {
  explicit Harness(AgentConfig config = Config())
      : backend(MakeBackend(config)),
        agent(config, *backend, &link),
        period_s(config.control.period_s) {}

  void Tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      agent.Tick(wall_s);
      wall_s += period_s;
    }
  }
  // Ticks until the agent is no longer active; false if that takes more than max_ticks.
  bool RunToEnd(int max_ticks = 200000) {
    for (int i = 0; i < max_ticks; ++i) {
      Tick();
      if (!agent.active()) return true;
    }
    return false;
  }

  RecordingLink link;
  std::unique_ptr<FreezableBackend> backend;
  Agent agent;
  double period_s;
  double wall_s = 100;
};

}  // namespace furrow::agent::testing_support
