// Agent: furrow-agent's mission logic — orders and commands in, the control loop against a
// RobotBackend, state and telemetry out through a fleet::RobotLink.
//
// Contract:
//  - OnMission() / OnCommand() may be called from any thread (Fast DDS listener threads); they
//    only queue. Everything else runs on the control loop's thread: Tick() once per control
//    period (config.period_s of backend time), with the wall clock's reading for the state and
//    telemetry cadences.
//  - Orders: a repeated dispatch_id is ignored; an order for another mission while one is
//    accepted, running or paused is rejected by staying on the current mission (the state keeps
//    showing its mission and dispatch ids); a new dispatch of the current mission only updates
//    the echoed dispatch_id. Otherwise the order is checked as furrowd checks a mission
//    document (robot, step, segments, a path with length); one that fails is acknowledged
//    with mode aborted and the reason in `detail`. A sound one is acknowledged accepted
//    (echoing dispatch_id) at once; the same Tick() then rebuilds the path with
//    SamplePath(order.segments, order.robot, order.sample_step_m), which takes up to seconds
//    for a whole farm on a loaded machine, and goes running (or aborted, with the reason, should
//    the backend refuse the mission).
//  - Tracking: MissionTracker::Update() every period of mission time; mission time stops while
//    paused or held. Telemetry samples (seq from 0 per mission, no gaps) are taken at
//    telemetry_hz of mission time and at the mission's last period, and sent in batches every
//    telemetry_batch_period_s of wall time and when the mission ends.
//  - Ends: completed (progress 1) at the path's end; aborted (detail: the RunOutcome name) on the
//    lateral-error or timeout rule; cancelled on a cancel command. Zero velocity after each.
//  - Commands (dedup by command_id, echoed once applied, also when they do not apply):
//    cancel, pause (zero velocity, mode paused, mission time stops), resume.
//  - Safety holds (zero velocity, mission time stops, mode paused with the reason in detail,
//    released by themselves): no pose for pose_timeout_s of backend time; the link to furrowd
//    lost for more than link_timeout_s when on_link_loss is kStop (kContinue keeps going; the
//    link keeps the unacknowledged telemetry). Idle robots are always commanded zero.
//  - Progress file (config.progress_path non-empty): while a mission is active its progress
//    (AgentProgress) is written atomically every progress_period_s of wall time and at once on
//    acceptance, pause and resume; it is removed when the mission ends. An agent constructed
//    over a progress file reports that mission paused (detail "resuming: ...") and waits up to
//    resume_wait_s of wall time for its order; an order of that mission with the same path
//    (OrderPathHash) resumes it at the saved arc length, with mission time, seq numbering and
//    the pause as saved. A file that is unreadable, of another format version or robot, an
//    order of another mission or path, or no order in time: one log line ("progress") saying
//    why, the file is removed and the agent goes on as without it.
//  - State: published at every change of mode, ids or detail, and every state_period_s of
//    wall time otherwise. Shutdown() commands zero velocity, aborts an active mission (detail
//    "agent stopped"), flushes telemetry and publishes the final state.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "backend.h"
#include "dds/robot_link.h"
#include "dds/types.h"
#include "engine/simulation.h"
#include "engine/tracker.h"
#include "progress_file.h"

namespace furrow::agent {

enum class LinkLossPolicy { kContinue, kStop };

struct AgentConfig {
  std::string robot_id;
  // Controller, progress rules and period; the robot's limits come with each order.
  SimulationConfig control;
  // The plant the tracker turns stops for (and the simulator drives) on every mission; none:
  // each order's robot's, PlantForRobot(order.robot). control.plant.kind is not used.
  std::optional<PlantKind> fixed_plant;
  double telemetry_hz = 10;
  double telemetry_batch_period_s = 0.2;  // wall time
  double state_period_s = 0.2;            // wall time
  double pose_timeout_s = 1;              // backend time
  double link_timeout_s = 5;              // wall time
  LinkLossPolicy on_link_loss = LinkLossPolicy::kContinue;
  std::string progress_path;     // "" = no progress file
  double progress_period_s = 1;  // wall time between progress writes
  double resume_wait_s = 10;     // wall time to wait for the order of a saved mission
  // Receives one (event, message) per event: accepted, rejected, ended, command, hold,
  // progress, resumed;
  // null = silent.
  std::function<void(const std::string& event, const std::string& message)> log;
};

class Agent {
 public:
  // `backend` and `link` must outlive the agent; `link` may be null until AttachLink().
  Agent(AgentConfig config, RobotBackend& backend, fleet::RobotLink* link);

  void AttachLink(fleet::RobotLink* link) { link_ = link; }
  void OnMission(const fleet::MissionOrder& order);
  void OnCommand(const fleet::Command& command);

  void Tick(double wall_now_s);
  void Shutdown(double wall_now_s);

  const fleet::RobotState& state() const { return state_; }
  // The command given to the backend in the last Tick().
  const VelocityCommand& last_command() const { return last_command_; }
  bool active() const;  // accepted, running or paused

 private:
  void DrainInbox(double wall_now_s);
  void HandleOrder(const fleet::MissionOrder& order, double wall_now_s);
  Status ValidateOrder(const fleet::MissionOrder& order) const;
  void BuildAcceptedPath();
  Status StartTracking(const fleet::MissionOrder& order, double start_s_m);
  void LoadProgress();
  bool ResumeFrom(const fleet::MissionOrder& order);
  void DropProgress(const std::string& why);
  void SaveProgress(double wall_now_s);
  void HandleCommand(const fleet::Command& command);
  VelocityCommand Control();
  void Finish(fleet::RobotMode mode, std::string detail);
  void TakeSample(const TrackStep& step, const PoseReading& reading);
  void FlushTelemetry(double wall_now_s);
  void UpdatePose();
  void Publish(double wall_now_s);
  void Log(const std::string& event, const std::string& message) const;

  const AgentConfig config_;
  RobotBackend& backend_;
  fleet::RobotLink* link_;

  std::mutex inbox_mu_;
  std::deque<fleet::MissionOrder> orders_;  // guarded by inbox_mu_
  std::deque<fleet::Command> commands_;     // guarded by inbox_mu_

  fleet::RobotState state_;
  std::unique_ptr<MissionTracker> tracker_;
  std::optional<fleet::MissionOrder> accepted_order_;  // accepted, its path not built yet
  bool paused_ = false;                                // by command
  int64_t steps_ = 0;                                  // control periods of mission time
  std::vector<fleet::TelemetrySample> pending_;
  double last_flush_wall_s_ = 0;
  double last_publish_wall_s_ = -1e9;
  bool changed_ = true;
  VelocityCommand last_command_;
  // Progress file: the saved mission waiting for its order, when to give up waiting, the
  // running mission's path hash and reference arc length, and when it was last written.
  std::optional<AgentProgress> saved_;
  double resume_deadline_wall_s_ = -1;  // set on the first Tick() with saved_
  uint64_t path_hash_ = 0;
  double path_s_m_ = 0;
  double last_progress_wall_s_ = -1e9;
  bool progress_due_ = false;  // write on the next Tick()
};

}  // namespace furrow::agent
