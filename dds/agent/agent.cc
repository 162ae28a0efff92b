#include "agent.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "engine/path.h"
#include "engine/planner.h"

namespace furrow::agent {

namespace {

using fleet::RobotMode;

std::string OutcomeDetail(RunOutcome outcome, const TrackStep& step, double time_s,
                          double timeout_s) {
  char buf[160];
  if (outcome == RunOutcome::kLateralErrorAbort) {
    std::snprintf(buf, sizeof buf, "%s: %.3f m off the path", RunOutcomeName(outcome),
                  step.lateral_error_m);
  } else {
    std::snprintf(buf, sizeof buf, "%s: %.1f s > %.1f s", RunOutcomeName(outcome), time_s,
                  timeout_s);
  }
  return buf;
}

}  // namespace

Agent::Agent(AgentConfig config, RobotBackend& backend, fleet::RobotLink* link)
    : config_(std::move(config)), backend_(backend), link_(link) {
  state_.robot_id = config_.robot_id;
  UpdatePose();
  LoadProgress();
}

void Agent::LoadProgress() {
  if (config_.progress_path.empty()) return;
  StatusOr<AgentProgress> saved = ReadProgressFile(config_.progress_path);
  if (saved.status().code() == StatusCode::kNotFound) return;
  if (!saved.ok()) return DropProgress(saved.status().message());
  if (saved->robot_id != config_.robot_id) {
    return DropProgress("written by robot '" + saved->robot_id + "'");
  }
  saved_ = *saved;
  state_.mission_id = saved_->mission_id;
  state_.run_id = saved_->run_id;
  state_.dispatch_id = saved_->dispatch_id;
  state_.mode = RobotMode::kPaused;
  state_.detail =
      "resuming: waiting for the order of mission " + std::to_string(saved_->mission_id);
  state_.progress = saved_->progress;
  state_.last_seq = saved_->last_seq;
  state_.mission_time_s = saved_->mission_time_s;
  state_.restart_count = saved_->restart_count;
  paused_ = saved_->paused;
  char what[160];
  std::snprintf(what, sizeof what, "mission %lld at %.2f m (seq %lld)%s: waiting for its order",
                static_cast<long long>(saved_->mission_id), saved_->path_s_m,
                static_cast<long long>(saved_->last_seq), saved_->paused ? ", paused" : "");
  Log("progress", what);
}

void Agent::DropProgress(const std::string& why) {
  Log("progress", "progress file " + config_.progress_path + ": " + why + "; starting clean");
  if (Status s = RemoveProgressFile(config_.progress_path); !s.ok()) {
    Log("error", "progress file: " + s.message());
  }
  if (saved_) {
    saved_.reset();
    // The saved mission is not taken up: say so, as a robot restarted without it.
    state_.mode = RobotMode::kIdle;
    state_.mission_id = 0;
    state_.run_id = 0;
    state_.dispatch_id = 0;
    state_.last_seq = -1;
    state_.progress = 0;
    state_.mission_time_s = 0;
    state_.restart_count = 0;
    state_.detail.clear();
    paused_ = false;
    changed_ = true;
  }
}

void Agent::SaveProgress(double wall_now_s) {
  if (config_.progress_path.empty() || !tracker_) return;
  if (!progress_due_ && wall_now_s - last_progress_wall_s_ < config_.progress_period_s) return;
  AgentProgress p;
  p.robot_id = config_.robot_id;
  p.mission_id = state_.mission_id;
  p.run_id = state_.run_id;
  p.dispatch_id = state_.dispatch_id;
  p.path_hash = path_hash_;
  p.path_s_m = path_s_m_;
  p.last_seq = state_.last_seq;
  p.steps = steps_;
  p.mission_time_s = state_.mission_time_s;
  p.progress = state_.progress;
  p.paused = paused_;
  p.restart_count = state_.restart_count;
  if (Status s = WriteProgressFile(config_.progress_path, p); !s.ok()) {
    Log("error", "progress file: " + s.message());
  }
  last_progress_wall_s_ = wall_now_s;
  progress_due_ = false;
}

bool Agent::active() const {
  return state_.mode == RobotMode::kAccepted || state_.mode == RobotMode::kRunning ||
         state_.mode == RobotMode::kPaused;
}

void Agent::OnMission(const fleet::MissionOrder& order) {
  std::lock_guard<std::mutex> lock(inbox_mu_);
  orders_.push_back(order);
}

void Agent::OnCommand(const fleet::Command& command) {
  std::lock_guard<std::mutex> lock(inbox_mu_);
  commands_.push_back(command);
}

void Agent::Tick(double wall_now_s) {
  if (saved_ && resume_deadline_wall_s_ < 0) {
    resume_deadline_wall_s_ = wall_now_s + config_.resume_wait_s;
  }
  DrainInbox(wall_now_s);
  // The path of an order is built after its acceptance went out: sampling a whole farm takes
  // up to seconds on a loaded machine, which furrowd (and whoever dispatched) need not wait for.
  if (accepted_order_) BuildAcceptedPath();
  if (saved_ && wall_now_s >= resume_deadline_wall_s_) {
    char why[120];
    std::snprintf(why, sizeof why, "no order of mission %lld within %.1f s",
                  static_cast<long long>(saved_->mission_id), config_.resume_wait_s);
    DropProgress(why);
  }
  if (state_.mode == RobotMode::kAccepted) {
    state_.mode = RobotMode::kRunning;
    changed_ = true;
  }
  // Waiting for a saved mission's order, the robot stands still.
  const bool driving = active() && tracker_ != nullptr;
  const VelocityCommand command = driving ? Control() : VelocityCommand{};
  SaveProgress(wall_now_s);
  if (driving) {
    backend_.SendVelocity(command);
  } else {
    backend_.Stop();
  }
  last_command_ = command;
  backend_.Advance();
  UpdatePose();
  if (wall_now_s - last_flush_wall_s_ >= config_.telemetry_batch_period_s) {
    FlushTelemetry(wall_now_s);
  }
  Publish(wall_now_s);
}

void Agent::Shutdown(double wall_now_s) {
  backend_.Stop();
  last_command_ = {};
  if (active()) Finish(RobotMode::kAborted, "agent stopped");
  FlushTelemetry(wall_now_s);
  changed_ = true;
  Publish(wall_now_s);
}

void Agent::DrainInbox(double wall_now_s) {
  std::deque<fleet::MissionOrder> orders;
  std::deque<fleet::Command> commands;
  {
    std::lock_guard<std::mutex> lock(inbox_mu_);
    orders.swap(orders_);
    commands.swap(commands_);
  }
  for (const fleet::MissionOrder& order : orders) HandleOrder(order, wall_now_s);
  for (const fleet::Command& command : commands) HandleCommand(command);
}

void Agent::HandleOrder(const fleet::MissionOrder& order, double wall_now_s) {
  if (order.robot_id != config_.robot_id) return;
  if (saved_ && ResumeFrom(order)) {
    Publish(wall_now_s);
    return;
  }
  if (order.dispatch_id == state_.dispatch_id && state_.mission_id != 0) return;  // a re-send
  if (active()) {
    if (order.mission_id == state_.mission_id) {
      // furrowd dispatched the mission being worked on again (e.g. after its restart).
      state_.dispatch_id = order.dispatch_id;
    } else {
      Log("rejected", "mission " + std::to_string(order.mission_id) + " (dispatch " +
                          std::to_string(order.dispatch_id) + "): busy with mission " +
                          std::to_string(state_.mission_id));
    }
    changed_ = true;  // the state shows what the robot works on
    return;
  }

  FlushTelemetry(wall_now_s);  // anything left of the previous mission
  tracker_.reset();
  paused_ = false;
  steps_ = 0;
  state_.mission_id = order.mission_id;
  state_.run_id = order.run_id;  // echoed in the state and the telemetry: furrowd's key
  state_.dispatch_id = order.dispatch_id;
  state_.progress = 0;
  state_.last_seq = -1;
  state_.mission_time_s = 0;
  state_.restart_count = 0;
  state_.resumed_at_s_m = 0;
  state_.detail.clear();
  changed_ = true;

  const Status status = ValidateOrder(order);
  if (!status.ok()) {
    state_.mode = RobotMode::kAborted;
    state_.detail = "invalid mission: " + status.message();
    Log("rejected", "mission " + std::to_string(order.mission_id) + ": " + state_.detail);
  } else {
    state_.mode = RobotMode::kAccepted;
    accepted_order_ = order;
    const double length_m = SummarizeSegments(order.segments).path_length_m;
    char what[160];
    std::snprintf(what, sizeof what, "mission %lld (dispatch %u, %zu segments, %.1f m)",
                  static_cast<long long>(order.mission_id), order.dispatch_id,
                  order.segments.size(), length_m);
    Log("accepted", what);
  }
  Publish(wall_now_s);
}

void Agent::BuildAcceptedPath() {
  const fleet::MissionOrder order = std::move(*accepted_order_);
  accepted_order_.reset();
  if (Status s = StartTracking(order, order.start_s_m); !s.ok()) {
    Finish(RobotMode::kAborted, "invalid mission: " + s.message());
  }
}

Status Agent::ValidateOrder(const fleet::MissionOrder& order) const {
  // Any participant on an unsecured domain may publish an order: check it as furrowd checks a
  // mission document, before its path is built.
  Status status = order.robot.Validate();
  if (status.ok() && !(std::isfinite(order.sample_step_m) && order.sample_step_m > 0)) {
    status = Status::InvalidArgument("sample_step_m must be positive and finite");
  }
  if (status.ok()) {
    status = ValidateSegments(order.segments, order.sample_step_m, PlanLimits().max_path_samples);
  }
  if (status.ok()) status = ValidateReverse(order.segments, order.robot);
  // A tracker needs two samples: a path of segments without length has one.
  if (status.ok() && PathSampleCount(order.segments, order.sample_step_m) < 2) {
    status = Status::InvalidArgument("the path has no length");
  }
  return status;
}

Status Agent::StartTracking(const fleet::MissionOrder& order, double start_s_m) {
  PlanParams params;
  params.robot = order.robot;
  params.sample_step_m = order.sample_step_m;
  SimulationConfig tracking = ConfigForRobot(config_.control, order.robot);
  tracking.plant.kind = config_.fixed_plant.value_or(PlantForRobot(order.robot));
  StatusOr<std::unique_ptr<MissionTracker>> tracker =
      MissionTracker::Create(MissionFromSegments(order.segments, params), tracking);
  if (!tracker.ok()) return tracker.status();
  if (start_s_m != 0) {
    if (Status s = (*tracker)->StartAt(start_s_m); !s.ok()) return s;
  }
  if (Status s = backend_.BeginMission((*tracker)->mission(), start_s_m); !s.ok()) return s;
  tracker_ = std::move(*tracker);
  path_hash_ = OrderPathHash(order);
  path_s_m_ = start_s_m;
  progress_due_ = true;
  return Status::Ok();
}

bool Agent::ResumeFrom(const fleet::MissionOrder& order) {
  const AgentProgress saved = *saved_;
  if (order.mission_id != saved.mission_id) {
    DropProgress("furrowd assigns mission " + std::to_string(order.mission_id) + ", not " +
                 std::to_string(saved.mission_id));
    return false;
  }
  if (order.run_id != saved.run_id) {
    DropProgress("furrowd assigns run " + std::to_string(order.run_id) + " of mission " +
                 std::to_string(order.mission_id) + ", not run " + std::to_string(saved.run_id));
    return false;
  }
  if (OrderPathHash(order) != saved.path_hash) {
    DropProgress("the order of mission " + std::to_string(order.mission_id) + " has another path");
    return false;
  }
  Status status = ValidateOrder(order);
  if (status.ok()) status = StartTracking(order, saved.path_s_m);
  if (!status.ok()) {
    DropProgress(status.message());
    return false;
  }
  saved_.reset();
  steps_ = saved.steps;
  paused_ = saved.paused;
  state_.dispatch_id = order.dispatch_id;
  // furrowd logs a resumed_after_restart event when the count grows.
  state_.restart_count = saved.restart_count + 1;
  state_.resumed_at_s_m = saved.path_s_m;
  // Running (Control() turns it to paused when it was): furrowd's run goes on. Accepted would
  // read as a step back in the mission's lifecycle.
  state_.mode = RobotMode::kRunning;
  state_.detail.clear();
  changed_ = true;
  char what[160];
  std::snprintf(what, sizeof what, "mission %lld (dispatch %u) at %.2f m of %.1f m, seq %lld",
                static_cast<long long>(order.mission_id), order.dispatch_id, saved.path_s_m,
                tracker_->length_m(), static_cast<long long>(saved.last_seq + 1));
  Log("resumed", what);
  return true;
}

void Agent::HandleCommand(const fleet::Command& command) {
  if (command.robot_id != config_.robot_id) return;
  if (command.command_id == state_.command_id && state_.command_id != 0) return;  // a re-send
  const bool applies = active() && command.mission_id == state_.mission_id;
  if (applies) {
    switch (command.kind) {
      case fleet::CommandKind::kCancel:
        Finish(RobotMode::kCancelled, "");
        break;
      case fleet::CommandKind::kPause:
        paused_ = true;
        break;
      case fleet::CommandKind::kResume:
        paused_ = false;
        break;
    }
    if (saved_) saved_->paused = paused_;
    progress_due_ = true;
  }
  Log("command", std::string(fleet::CommandKindName(command.kind)) + " " +
                     std::to_string(command.command_id) + " for mission " +
                     std::to_string(command.mission_id) +
                     (applies ? " applied" : " does not apply"));
  state_.command_id = command.command_id;  // echoed either way, so furrowd stops re-sending
  changed_ = true;
}

VelocityCommand Agent::Control() {
  const std::optional<PoseReading> reading = backend_.LatestPose();
  std::string hold;
  if (!reading || backend_.now_s() - reading->stamp_s > config_.pose_timeout_s) {
    hold = "holding: pose stale";
  } else if (config_.on_link_loss == LinkLossPolicy::kStop && link_ != nullptr &&
             link_->seconds_since_link_up() > config_.link_timeout_s) {
    hold = "holding: link to furrowd lost";
  }
  const RobotMode mode = paused_ || !hold.empty() ? RobotMode::kPaused : RobotMode::kRunning;
  if (mode != state_.mode || hold != state_.detail) {
    if (hold != state_.detail) Log("hold", hold.empty() ? "released" : hold);
    state_.mode = mode;
    state_.detail = hold;
    changed_ = true;
  }
  if (mode == RobotMode::kPaused) return {};

  const double time_s = static_cast<double>(steps_) * config_.control.period_s;
  const TrackStep step = tracker_->Update(reading->measured, reading->true_pose, time_s);
  state_.mission_time_s = time_s;
  path_s_m_ = step.reference.s_m;
  // The projection may step back a little within a piece; progress reported only grows.
  state_.progress = std::max(state_.progress, step.progress);
  // Samples at telemetry_hz of mission time, and the last period of the mission.
  if (step.finished || time_s * config_.telemetry_hz + 1e-9 >= state_.last_seq + 1.0) {
    TakeSample(step, *reading);
  }
  if (step.finished) {
    if (step.outcome == RunOutcome::kReachedEnd) {
      Finish(RobotMode::kCompleted, "");
    } else {
      Finish(RobotMode::kAborted, OutcomeDetail(step.outcome, step, time_s, tracker_->timeout_s()));
    }
    return {};
  }
  ++steps_;
  return step.command;
}

void Agent::TakeSample(const TrackStep& step, const PoseReading& reading) {
  fleet::TelemetrySample sample;
  sample.seq = ++state_.last_seq;
  sample.t_s = state_.mission_time_s;
  sample.x_m = reading.true_pose.x_m;
  sample.y_m = reading.true_pose.y_m;
  sample.heading_rad = reading.true_pose.theta_rad;
  sample.speed_mps = reading.true_speed_mps;
  sample.lateral_error_m = step.lateral_error_m;
  sample.heading_error_rad = step.heading_error_rad;
  sample.segment = step.segment;
  sample.path_s_m = step.reference.s_m;
  pending_.push_back(sample);
}

void Agent::Finish(RobotMode mode, std::string detail) {
  // The sample count lets a soak test check that furrowd stored every one.
  Log("ended", "mission " + std::to_string(state_.mission_id) + ": " +
                   (mode == RobotMode::kCompleted   ? std::string("completed")
                    : mode == RobotMode::kCancelled ? std::string("cancelled")
                                                    : "aborted (" + detail + ")") +
                   ", " + std::to_string(state_.last_seq + 1) + " telemetry samples");
  state_.mode = mode;
  state_.detail = std::move(detail);
  tracker_.reset();
  accepted_order_.reset();
  paused_ = false;
  changed_ = true;
  if (!config_.progress_path.empty()) {
    saved_.reset();
    if (Status s = RemoveProgressFile(config_.progress_path); !s.ok()) {
      Log("error", "progress file: " + s.message());
    }
  }
  // The batch goes out with this Tick's flush check forced.
  last_flush_wall_s_ = -1e9;
}

void Agent::FlushTelemetry(double wall_now_s) {
  last_flush_wall_s_ = wall_now_s;
  if (pending_.empty() || link_ == nullptr) return;
  if (Status s = link_->SendTelemetry(state_.mission_id, state_.run_id, std::move(pending_));
      !s.ok()) {
    // The link keeps what it could not send for the re-send after a reconnect.
    Log("error", "telemetry: " + s.message());
  }
  pending_.clear();
}

void Agent::UpdatePose() {
  if (const std::optional<PoseReading> reading = backend_.LatestPose()) {
    state_.x_m = reading->true_pose.x_m;
    state_.y_m = reading->true_pose.y_m;
    state_.heading_rad = reading->true_pose.theta_rad;
    state_.speed_mps = reading->true_speed_mps;
  }
}

void Agent::Publish(double wall_now_s) {
  if (link_ == nullptr) return;
  if (!changed_ && wall_now_s - last_publish_wall_s_ < config_.state_period_s) return;
  if (Status s = link_->PublishState(state_); !s.ok()) Log("error", "state: " + s.message());
  changed_ = false;
  last_publish_wall_s_ = wall_now_s;
}

void Agent::Log(const std::string& event, const std::string& message) const {
  if (config_.log) config_.log(event, message);
}

}  // namespace furrow::agent
