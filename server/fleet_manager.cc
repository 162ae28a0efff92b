#include "server/fleet_manager.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include "api/codec.h"
#include "dds/robot_certificates.h"
#include "server/run_reports.h"

namespace furrow::server {
namespace {

using fleet::RobotMode;
using nlohmann::json;
using storage::MissionStatus;
using SteadyClock = std::chrono::steady_clock;

constexpr int64_t kIdEpochUnixS = 1577836800;  // 2020-01-01T00:00:00Z
constexpr auto kTick = std::chrono::milliseconds(100);

SteadyClock::duration Seconds(double s) {
  return std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(s));
}

Status FailedPrecondition(std::string message) {
  return Status(StatusCode::kFailedPrecondition, std::move(message));
}

bool IsTerminal(MissionStatus status) {
  return status == MissionStatus::kCompleted || status == MissionStatus::kAborted ||
         status == MissionStatus::kCancelled;
}

bool IsWorking(RobotMode mode) {
  return mode == RobotMode::kAccepted || mode == RobotMode::kRunning || mode == RobotMode::kPaused;
}

std::optional<RobotMode> ParseMode(const std::string& name) {
  for (RobotMode mode :
       {RobotMode::kIdle, RobotMode::kAccepted, RobotMode::kRunning, RobotMode::kPaused,
        RobotMode::kCompleted, RobotMode::kAborted, RobotMode::kCancelled}) {
    if (name == fleet::RobotModeName(mode)) return mode;
  }
  return std::nullopt;
}

// The mission status a robot's mode stands for; nullopt for idle (no claim about the mission).
std::optional<MissionStatus> StatusForMode(RobotMode mode) {
  switch (mode) {
    case RobotMode::kIdle:
      return std::nullopt;
    case RobotMode::kAccepted:
      return MissionStatus::kAccepted;
    case RobotMode::kRunning:
    case RobotMode::kPaused:
      return MissionStatus::kRunning;
    case RobotMode::kCompleted:
      return MissionStatus::kCompleted;
    case RobotMode::kAborted:
      return MissionStatus::kAborted;
    case RobotMode::kCancelled:
      return MissionStatus::kCancelled;
  }
  return std::nullopt;
}

// The next status on the way from `from` to `to`: the forward lifecycle is walked one step at a
// time (the Store allows no skips); aborted and cancelled are reached directly.
MissionStatus NextStep(MissionStatus from, MissionStatus to) {
  if (to == MissionStatus::kAborted || to == MissionStatus::kCancelled) return to;
  if (from == MissionStatus::kDispatched) return MissionStatus::kAccepted;
  if (from == MissionStatus::kAccepted) return MissionStatus::kRunning;
  return MissionStatus::kCompleted;
}

// A report of an earlier step (accepted while running: an agent that restarted and took the
// same order afresh) is no step back and must not be walked forward to completed.
bool IsBehind(MissionStatus reported, MissionStatus current) {
  return reported == MissionStatus::kAccepted && current == MissionStatus::kRunning;
}

struct Robot {
  std::string id;
  bool alive = false;
  bool have_state = false;
  fleet::RobotState state;
  int64_t last_seen_unix_ms = 0;
  SteadyClock::time_point last_persist{};
  std::string persisted_status;  // status at the last UpsertRobot, "" before any
  bool dirty = false;            // changed since the last UpsertRobot
};

// A mission that is active in the Store and followed here, with its current run.
struct Tracked {
  int64_t mission_id = 0;
  int64_t run_id = 0;
  std::string robot_id;
  MissionStatus status = MissionStatus::kDispatched;
  double progress = 0;
  double emitted_progress = -1;  // progress in the last status event
  uint32_t dispatch_id = 0;
  std::optional<fleet::MissionOrder> order;  // set until the robot echoes it
  std::optional<fleet::Command> cancel;      // set until the robot echoes it
  // The operator's pause wish and its command, set until the robot echoes it.
  bool pause_wanted = false;
  std::optional<fleet::Command> pause;
  SteadyClock::time_point next_send{};
  // Taken over from the Store at start: the robot's report of this mission counts as the echo
  // whatever its dispatch id (the order may predate this process).
  bool resumed = false;
  // The robot is away (offline, or not seen since furrowd started): the run is aborted at this
  // time unless the robot is seen before.
  std::optional<SteadyClock::time_point> lost_deadline;
  bool link_lost = false;      // a link_lost event is logged and no link_restored after it
  uint32_t restarts_seen = 0;  // the robot's restart_count already logged for this run
};

struct Subscriber {
  int64_t mission_id = 0;
  double min_period_s = 0.2;
  double next_t_s = -std::numeric_limits<double>::infinity();
  std::function<void(const api::FleetEvent&)> on_event;
  bool ended = false;  // the final status went out
};

// What the link's callbacks and the telemetry writer hand to the worker. Shared, because the
// writer may still run a copy of its commit callback after the manager cleared it.
struct Inbox {
  struct Item {
    bool is_state = false;
    fleet::RobotState state;  // is_state
    std::string robot_id;
    bool alive = false;  // !is_state
    int64_t at_unix_ms = 0;
  };
  std::mutex mu;
  std::condition_variable cv;
  bool stopped = false;
  std::deque<Item> items;
  std::set<int64_t> committed;  // runs with newly committed telemetry
  struct Sender {
    std::string robot_id;
    int64_t mission_id = 0;
  };
  std::map<int64_t, Sender> run_senders;  // who sends each run's telemetry
};

json StateJson(const Robot& robot, const std::string& status) {
  const fleet::RobotState& s = robot.state;
  return {{"status", status},
          {"mission_id", s.mission_id},
          {"run_id", s.run_id},
          {"mode", robot.have_state ? fleet::RobotModeName(s.mode) : ""},
          {"progress", s.progress},
          {"x_m", s.x_m},
          {"y_m", s.y_m},
          {"heading_rad", s.heading_rad},
          {"speed_mps", s.speed_mps},
          {"dispatch_id", s.dispatch_id},
          {"command_id", s.command_id},
          {"detail", s.detail}};
}

// The data of a "lifecycle" event.
json LifecycleJson(const storage::MissionEventRecord& e) {
  return {{"mission_id", e.mission_id},
          {"event", storage::MissionEventKindName(e.kind)},
          {"at_unix_ms", e.at_unix_ms},
          {"path_s_m", e.path_s_m ? json(*e.path_s_m) : json()}};
}

class Manager;

class SubscriptionImpl : public api::Fleet::Subscription {
 public:
  SubscriptionImpl(Manager* manager, uint64_t id) : manager_(manager), id_(id) {}
  ~SubscriptionImpl() override;

 private:
  Manager* const manager_;
  const uint64_t id_;
};

class Manager : public FleetManager {
 public:
  explicit Manager(const FleetManagerOptions& options)
      : options_(options), store_(*options.store), inbox_(std::make_shared<Inbox>()) {}
  ~Manager() override { Stop(); }

  Status Load() {
    StatusOr<std::vector<storage::RobotRecord>> records = store_.ListRobots();
    if (!records.ok()) return records.status();
    for (const storage::RobotRecord& record : *records) {
      Robot& robot = robots_[record.id];
      robot.id = record.id;
      robot.last_seen_unix_ms = record.last_seen_unix_ms;
      robot.persisted_status = "offline";
      json state = json::parse(record.state_json, nullptr, false);
      if (!state.is_object()) continue;
      fleet::RobotState& s = robot.state;
      s.robot_id = record.id;
      s.mission_id = state.value("mission_id", int64_t{0});
      s.run_id = state.value("run_id", int64_t{0});
      s.progress = state.value("progress", 0.0);
      s.x_m = state.value("x_m", 0.0);
      s.y_m = state.value("y_m", 0.0);
      s.heading_rad = state.value("heading_rad", 0.0);
      s.speed_mps = state.value("speed_mps", 0.0);
      s.dispatch_id = state.value("dispatch_id", uint32_t{0});
      s.command_id = state.value("command_id", uint32_t{0});
      s.detail = state.value("detail", "");
      if (auto mode = ParseMode(state.value("mode", ""))) {
        s.mode = *mode;
        robot.have_state = true;
      }
      SeeIds(s);
    }
    // Every robot not seen yet gets the full grace from now (see the header).
    const auto deadline = Now() + Seconds(options_.robot_lost_grace_s);
    for (MissionStatus status :
         {MissionStatus::kDispatched, MissionStatus::kAccepted, MissionStatus::kRunning}) {
      storage::MissionFilter filter;
      filter.status = status;
      storage::ListQuery page;
      page.limit = 500;
      for (;;) {
        StatusOr<std::vector<storage::MissionRecord>> missions = store_.ListMissions(filter, page);
        if (!missions.ok()) return missions.status();
        for (const storage::MissionRecord& record : *missions) {
          Tracked tracked;
          tracked.mission_id = record.id;
          tracked.run_id = record.current_run_id;
          tracked.robot_id = record.robot_id;
          tracked.status = record.status;
          tracked.resumed = true;
          tracked.lost_deadline = deadline;
          if (status == MissionStatus::kDispatched) {
            StatusOr<fleet::MissionOrder> order = BuildOrder(record);
            if (!order.ok()) return order.status();
            tracked.order = std::move(order).value();
            tracked.dispatch_id = NextId();
            tracked.order->dispatch_id = tracked.dispatch_id;
          }
          if (Status s = RestoreFromEvents(tracked); !s.ok()) return s;
          Robot& robot = robots_[record.robot_id];
          robot.id = record.robot_id;
          SetOwner(record.current_run_id, record.id, record.robot_id);
          tracked_[record.id] = std::move(tracked);
          Log(LogLevel::kInfo, "mission_resumed",
              {{"mission_id", record.id},
               {"run_id", record.current_run_id},
               {"robot_id", record.robot_id},
               {"status", storage::MissionStatusName(record.status)}});
        }
        if (static_cast<int>(missions->size()) < page.limit) break;
        page.after_id = missions->back().id;
      }
    }
    return Status::Ok();
  }

  fleet::FleetLinkCallbacks LinkCallbacks() override {
    fleet::FleetLinkCallbacks callbacks;
    callbacks.on_state = [this](const fleet::RobotState& state) {
      Inbox::Item item;
      item.is_state = true;
      item.state = state;
      item.robot_id = state.robot_id;
      Post(std::move(item));
    };
    callbacks.on_robot_alive = [this](const std::string& robot_id, bool alive) {
      Inbox::Item item;
      item.robot_id = robot_id;
      item.alive = alive;
      Post(std::move(item));
    };
    callbacks.on_telemetry = [this](const fleet::TelemetryBatch& batch) { OnTelemetry(batch); };
    return callbacks;
  }

  void Start(fleet::FleetLink* link) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (worker_.joinable() || stopped_) return;
      link_ = link;
    }
    reports_ = std::make_shared<RunReports>(&store_, options_.logger, options_.report_settle_s);
    store_.telemetry_writer().SetCommitCallback(
        [inbox = inbox_, reports = reports_](int64_t, int64_t run_id) {
          reports->Touch(run_id);  // a late sample of an ended run: its kept report is cleared
          {
            std::lock_guard<std::mutex> lock(inbox->mu);
            inbox->committed.insert(run_id);
          }
          inbox->cv.notify_one();
        });
    // A failed batch is neither stored nor acknowledged, so the robots re-send it; the log says
    // why (a full disk, a locked database).
    store_.telemetry_writer().SetFailureCallback([this](const Status& status, int64_t rows) {
      Log(LogLevel::kWarn, "telemetry_not_stored", {{"rows", rows}, {"error", status.ToString()}});
    });
    worker_ = std::thread([this] { Run(); });
  }

  void Stop() override {
    {
      std::lock_guard<std::mutex> lock(inbox_->mu);
      inbox_->stopped = true;
    }
    inbox_->cv.notify_one();
    std::lock_guard<std::mutex> stop_lock(stop_mu_);
    if (worker_.joinable()) {
      worker_.join();
      store_.telemetry_writer().SetCommitCallback(nullptr);
      store_.telemetry_writer().SetFailureCallback(nullptr);
      reports_->Stop();
    }
    std::lock_guard<std::mutex> lock(mu_);
    stopped_ = true;
    link_ = nullptr;
  }

  Status Dispatch(int64_t mission_id, const std::string& robot_id) override {
    // The order is built before taking the lock: decoding a large mission takes a while.
    StatusOr<storage::MissionRecord> record = store_.GetMission(mission_id);
    if (!record.ok()) return record.status();
    StatusOr<fleet::MissionOrder> order = BuildOrder(*record);
    if (!order.ok()) return order.status();

    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_ || link_ == nullptr) return Status::Internal("the fleet link is not running");
    if (Status s = RequireOnline(robot_id); !s.ok()) return s;
    // Read again under the lock: a concurrent dispatch or cancel may have changed it.
    record = store_.GetMission(mission_id);
    if (!record.ok()) return record.status();
    const MissionStatus status = record->status;
    if (status != MissionStatus::kPlanned && status != MissionStatus::kAborted &&
        status != MissionStatus::kCancelled) {
      return FailedPrecondition("mission " + std::to_string(mission_id) + " is " +
                                storage::MissionStatusName(status) +
                                "; only planned, aborted or cancelled missions can be dispatched");
    }
    return StartRun(std::move(order).value(), storage::RunStart{robot_id}).status();
  }

  StatusOr<int64_t> ResumeRun(int64_t mission_id, const api::RunResume& resume) override {
    StatusOr<storage::MissionRecord> record = store_.GetMission(mission_id);
    if (!record.ok()) return record.status();
    StatusOr<fleet::MissionOrder> order = BuildOrder(*record);
    if (!order.ok()) return order.status();
    const double length_m = SummarizeSegments(order->segments).path_length_m;
    if (resume.from_s_m && *resume.from_s_m > length_m) {
      const std::string detail = "must be at most the path's length, " + Metres(length_m) +
                                 " (it is " + Metres(*resume.from_s_m) + ")";
      ErrorLocation where;
      where.name = "from_s_m";
      where.detail = detail;
      return Status::InvalidArgument("from_s_m " + detail).WithLocation(where);
    }

    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_ || link_ == nullptr) return Status::Internal("the fleet link is not running");
    // Read under the lock: a concurrent dispatch or resume may have made another run since.
    record = store_.GetMission(mission_id);
    if (!record.ok()) return record.status();
    StatusOr<storage::RunRecord> from = ResumableRun(*record);
    if (!from.ok()) return from.status();
    if (!resume.robot_id.empty() && resume.robot_id != from->robot_id) {
      return FailedPrecondition("run " + std::to_string(from->id) + " of mission " +
                                std::to_string(mission_id) + " was dispatched to robot '" +
                                from->robot_id + "', not to robot '" + resume.robot_id +
                                "': a run is resumed by the robot that drove it");
    }
    if (Status s = RequireOnline(from->robot_id); !s.ok()) return s;
    // Where the run stopped, as far as its stored samples confirm it, less the overlap; at its
    // own start when it confirmed nothing.
    const double start_s_m =
        resume.from_s_m
            ? *resume.from_s_m
            : std::clamp(from->confirmed_s_m ? *from->confirmed_s_m - options_.resume_overlap_m
                                             : from->start_s_m,
                         0.0, length_m);
    return StartRun(std::move(order).value(),
                    storage::RunStart{from->robot_id, start_s_m, from->id});
  }

  Status Cancel(int64_t mission_id) override {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_ || link_ == nullptr) return Status::Internal("the fleet link is not running");
    StatusOr<storage::MissionRecord> record = store_.GetMission(mission_id);
    if (!record.ok()) return record.status();
    auto tracked = tracked_.find(mission_id);
    if (record->status == MissionStatus::kPlanned || tracked == tracked_.end()) {
      if (record->status != MissionStatus::kPlanned && !storage::IsActive(record->status)) {
        return FailedPrecondition("mission " + std::to_string(mission_id) + " is " +
                                  storage::MissionStatusName(record->status) +
                                  "; only planned or active missions can be cancelled");
      }
      StatusOr<storage::MissionRecord> updated =
          store_.UpdateMissionStatus(mission_id, MissionStatus::kCancelled);
      if (!updated.ok()) return updated.status();
      if (record->current_run_id > 0) reports_->Touch(record->current_run_id);
      Tracked gone;
      gone.mission_id = mission_id;
      gone.run_id = record->current_run_id;
      gone.robot_id = record->robot_id;
      gone.status = MissionStatus::kCancelled;
      EmitStatus(gone);
      return Status::Ok();
    }
    Tracked& t = tracked->second;
    if (t.cancel) return Status::Ok();  // already on its way
    t.order.reset();                    // a cancel supersedes an unacknowledged order
    t.cancel = fleet::Command{t.robot_id, NextId(), mission_id, fleet::CommandKind::kCancel};
    t.next_send = {};
    SendDue(t, Now());
    Log(LogLevel::kInfo, "mission_cancel_sent",
        {{"mission_id", mission_id},
         {"robot_id", t.robot_id},
         {"command_id", t.cancel->command_id}});
    return Status::Ok();
  }

  Status Pause(int64_t mission_id) override { return AskPause(mission_id, true); }
  Status Resume(int64_t mission_id) override { return AskPause(mission_id, false); }

  std::vector<api::RobotView> ListRobots() override {
    std::vector<api::RobotView> views;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& [id, robot] : robots_) views.push_back(View(robot));
    }
    for (api::RobotView& view : views) AddCertificate(view);
    return views;
  }

  StatusOr<api::RobotView> GetRobot(const std::string& robot_id) override {
    api::RobotView view;
    {
      std::lock_guard<std::mutex> lock(mu_);
      auto robot = robots_.find(robot_id);
      if (robot == robots_.end()) {
        return Status::NotFound("robot '" + robot_id +
                                "' is not known (furrowd has never seen it)");
      }
      view = View(robot->second);
    }
    AddCertificate(view);
    return view;
  }

  std::unique_ptr<Subscription> Subscribe(
      int64_t mission_id, double max_telemetry_hz,
      std::function<void(const api::FleetEvent&)> on_event) override {
    // mu_ first: no status change can slip between reading the status and registering.
    std::lock_guard<std::mutex> lock(mu_);
    Tracked current;
    current.mission_id = mission_id;
    auto tracked = tracked_.find(mission_id);
    bool known = true;
    if (tracked != tracked_.end()) {
      current = tracked->second;
    } else if (StatusOr<storage::MissionRecord> record = store_.GetMission(mission_id);
               record.ok()) {
      current.status = record->status;
      current.robot_id = record->robot_id;
      current.run_id = record->current_run_id;
      if (IsTerminal(record->status)) {
        auto robot = robots_.find(record->robot_id);
        if (robot != robots_.end() && robot->second.state.mission_id == mission_id) {
          current.progress = robot->second.state.progress;
        }
      }
    } else {
      known = false;
    }
    std::lock_guard<std::mutex> subs_lock(subs_mu_);
    const uint64_t id = next_subscriber_id_++;
    Subscriber& subscriber = subscribers_[id];
    subscriber.mission_id = mission_id;
    subscriber.min_period_s = max_telemetry_hz > 0 ? 1.0 / max_telemetry_hz : 0;
    subscriber.on_event = std::move(on_event);
    if (known) Deliver(subscriber, StatusEvent(current));
    return std::make_unique<SubscriptionImpl>(this, id);
  }

  void Unsubscribe(uint64_t id) {
    std::lock_guard<std::mutex> lock(subs_mu_);
    subscribers_.erase(id);
  }

 private:
  // A robot that may take an order now (under mu_).
  Status RequireOnline(const std::string& robot_id) {
    auto robot = robots_.find(robot_id);
    if (robot == robots_.end()) {
      return Status::NotFound("robot '" + robot_id + "' is not known (furrowd has never seen it)");
    }
    const std::string robot_status = StatusOf(robot->second);
    if (robot_status != "online") {
      return FailedPrecondition("robot '" + robot_id + "' is " + robot_status +
                                BusyDetail(robot->second));
    }
    return Status::Ok();
  }

  // Creates the mission's new run and sends its order (under mu_, the robot online): what a
  // dispatch and the resume of a run share. Returns the run's id.
  StatusOr<int64_t> StartRun(fleet::MissionOrder order, const storage::RunStart& start) {
    const int64_t mission_id = order.mission_id;
    StatusOr<storage::RunRecord> run = store_.CreateRun(mission_id, start);
    if (!run.ok()) return run.status();
    SetOwner(run->id, mission_id, start.robot_id);

    Tracked& tracked = tracked_[mission_id];
    tracked = Tracked{};
    tracked.mission_id = mission_id;
    tracked.run_id = run->id;
    tracked.robot_id = start.robot_id;
    tracked.progress = ProgressAt(order.segments, start.start_s_m);
    tracked.dispatch_id = NextId();
    order.robot_id = start.robot_id;
    order.dispatch_id = tracked.dispatch_id;
    order.run_id = run->id;
    order.start_s_m = start.start_s_m;
    tracked.order = std::move(order);
    SendDue(tracked, Now());
    EmitStatus(tracked);
    Record(tracked, storage::MissionEventKind::kDispatched);
    json fields = {{"mission_id", mission_id},
                   {"run_id", run->id},
                   {"robot_id", start.robot_id},
                   {"dispatch_id", tracked.dispatch_id}};
    if (start.resumed_from_run_id != 0) {
      fields["resumed_from_run_id"] = start.resumed_from_run_id;
      fields["start_s_m"] = start.start_s_m;
    }
    Log(LogLevel::kInfo, "mission_dispatched", fields);
    Persist(robots_.at(start.robot_id));
    return run->id;
  }

  // The latest run of the mission when it can be resumed: aborted or cancelled.
  StatusOr<storage::RunRecord> ResumableRun(const storage::MissionRecord& record) {
    const std::string mission = "mission " + std::to_string(record.id);
    if (record.current_run_id == 0) {
      return FailedPrecondition(mission + " has no run to resume: it was never dispatched");
    }
    StatusOr<storage::RunRecord> run = store_.GetRun(record.current_run_id);
    if (!run.ok()) return run.status();
    const std::string latest = mission + "'s latest run " + std::to_string(run->id) + " is " +
                               storage::MissionStatusName(run->status);
    if (run->status == MissionStatus::kCompleted) {
      return FailedPrecondition(latest + ": it reached the end, there is nothing to resume");
    }
    if (storage::IsActive(run->status)) {
      return FailedPrecondition(latest +
                                ": a run still active is paused and resumed by POST "
                                "/v1/missions/" +
                                std::to_string(record.id) + "/pause and /resume without a body");
    }
    return run;
  }

  // The share of the path before `s_m`: a resumed run's progress before it moves.
  static double ProgressAt(const std::vector<Segment>& segments, double s_m) {
    const double length_m = SummarizeSegments(segments).path_length_m;
    return length_m > 0 ? std::clamp(s_m / length_m, 0.0, 1.0) : 0.0;
  }

  static std::string Metres(double value_m) {
    char text[48];
    std::snprintf(text, sizeof text, "%.2f m", value_m);
    return text;
  }

  // Pause and resume (under mu_ from AskPause on).
  Status AskPause(int64_t mission_id, bool pause) {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_ || link_ == nullptr) return Status::Internal("the fleet link is not running");
    StatusOr<storage::MissionRecord> record = store_.GetMission(mission_id);
    if (!record.ok()) return record.status();
    const std::string what = pause ? "paused" : "resumed";
    auto tracked = tracked_.find(mission_id);
    if (tracked == tracked_.end()) {
      if (record->status == MissionStatus::kPlanned) {
        return FailedPrecondition("mission " + std::to_string(mission_id) + " has no run to be " +
                                  what + ": it was never dispatched");
      }
      return FailedPrecondition("mission " + std::to_string(mission_id) + "'s run is " +
                                storage::MissionStatusName(record->status) +
                                "; only an active run can be " + what);
    }
    Tracked& t = tracked->second;
    if (t.cancel) {
      return FailedPrecondition("mission " + std::to_string(mission_id) + " is being cancelled");
    }
    if (t.pause_wanted == pause) return Status::Ok();  // asked already
    t.pause_wanted = pause;
    if (Status s = Record(t, pause ? storage::MissionEventKind::kPauseRequested
                                   : storage::MissionEventKind::kResumeRequested);
        !s.ok()) {
      t.pause_wanted = !pause;
      return s;
    }
    SendPause(t);
    return Status::Ok();
  }

  void SendPause(Tracked& t) {
    t.pause =
        fleet::Command{t.robot_id, NextId(), t.mission_id,
                       t.pause_wanted ? fleet::CommandKind::kPause : fleet::CommandKind::kResume};
    t.next_send = {};
    SendDue(t, Now());
    Log(LogLevel::kInfo, t.pause_wanted ? "mission_pause_sent" : "mission_resume_sent",
        {{"mission_id", t.mission_id},
         {"robot_id", t.robot_id},
         {"command_id", t.pause->command_id}});
  }

  // What the log of a mission taken over at start says since its last dispatch: the pause wish
  // (the last request, sent again unless the robot had confirmed it), whether the robot's link
  // was lost and not restored, and the agent restarts already logged.
  Status RestoreFromEvents(Tracked& t) {
    StatusOr<std::vector<storage::MissionEventRecord>> events =
        store_.ListMissionEvents(t.mission_id);
    if (!events.ok()) return events.status();
    std::optional<storage::MissionEventKind> asked, confirmed;
    for (const storage::MissionEventRecord& e : *events) {
      switch (e.kind) {
        case storage::MissionEventKind::kDispatched:
          asked.reset();
          confirmed.reset();
          t.link_lost = false;
          t.restarts_seen = 0;
          break;
        case storage::MissionEventKind::kPauseRequested:
        case storage::MissionEventKind::kResumeRequested:
          asked = e.kind;
          confirmed.reset();
          break;
        case storage::MissionEventKind::kPaused:
        case storage::MissionEventKind::kResumed:
          confirmed = e.kind;
          break;
        case storage::MissionEventKind::kResumedAfterRestart:
          ++t.restarts_seen;
          break;
        case storage::MissionEventKind::kLinkLost:
        case storage::MissionEventKind::kLinkRestored:
          t.link_lost = e.kind == storage::MissionEventKind::kLinkLost;
          break;
      }
    }
    if (!asked) return Status::Ok();
    t.pause_wanted = *asked == storage::MissionEventKind::kPauseRequested;
    const storage::MissionEventKind done =
        t.pause_wanted ? storage::MissionEventKind::kPaused : storage::MissionEventKind::kResumed;
    if (confirmed != done) {
      t.pause =
          fleet::Command{t.robot_id, NextId(), t.mission_id,
                         t.pause_wanted ? fleet::CommandKind::kPause : fleet::CommandKind::kResume};
    }
    return Status::Ok();
  }

  // The robot echoed the pause or resume command.
  void ConfirmPause(Tracked& t) {
    const bool paused = t.pause->kind == fleet::CommandKind::kPause;
    t.pause.reset();
    Record(t, paused ? storage::MissionEventKind::kPaused : storage::MissionEventKind::kResumed);
  }

  // Appends a mission event to the Store and to the mission's event streams.
  Status Record(const Tracked& t, storage::MissionEventKind kind,
                std::optional<double> path_s_m = std::nullopt) {
    storage::MissionEventRecord event;
    event.mission_id = t.mission_id;
    event.kind = kind;
    event.path_s_m = path_s_m;
    StatusOr<storage::MissionEventRecord> stored = store_.AppendMissionEvent(event);
    if (!stored.ok()) {
      Log(LogLevel::kError, "mission_event_failed",
          {{"mission_id", t.mission_id},
           {"event", storage::MissionEventKindName(kind)},
           {"error", stored.status().ToString()}});
      return stored.status();
    }
    Log(LogLevel::kInfo, "mission_event",
        {{"mission_id", t.mission_id},
         {"robot_id", t.robot_id},
         {"event", storage::MissionEventKindName(kind)}});
    const api::FleetEvent out{"lifecycle", LifecycleJson(*stored).dump(), false};
    std::lock_guard<std::mutex> lock(subs_mu_);
    for (auto& [id, subscriber] : subscribers_) {
      if (subscriber.mission_id == t.mission_id) Deliver(subscriber, out);
    }
    return Status::Ok();
  }

  SteadyClock::time_point Now() const { return options_.steady_now(); }

  void Log(LogLevel level, std::string_view event, const json& fields) {
    if (options_.logger) options_.logger->Log(level, event, fields);
  }

  void Post(Inbox::Item item) {
    item.at_unix_ms = options_.now_unix_ms();
    {
      std::lock_guard<std::mutex> lock(inbox_->mu);
      if (inbox_->stopped) return;
      inbox_->items.push_back(std::move(item));
    }
    inbox_->cv.notify_one();
  }

  StatusOr<fleet::MissionOrder> BuildOrder(const storage::MissionRecord& record) {
    json document = json::parse(record.document, nullptr, false);
    // The order carries segments; the robot samples its own path, so furrowd does not.
    api::MissionDecodeOptions segments_only;
    segments_only.sample_path = false;
    api::ApiResult<Mission> mission = api::MissionFromJson(document, segments_only);
    if (!mission.ok()) {
      return Status::Internal("stored mission " + std::to_string(record.id) +
                              " is invalid: " + mission.error().detail);
    }
    fleet::MissionOrder order;
    order.robot_id = record.robot_id;
    order.mission_id = record.id;
    order.run_id = record.current_run_id;
    order.segments = std::move(mission->segments);
    order.robot = mission->params.robot;
    order.sample_step_m = mission->params.sample_step_m;
    if (record.current_run_id > 0) {
      StatusOr<storage::RunRecord> run = store_.GetRun(record.current_run_id);
      if (!run.ok()) return run.status();
      order.start_s_m = run->start_s_m;
    }
    return order;
  }

  // Ids grow across restarts (see the header): time, then anything this process or a robot
  // has seen.
  uint32_t NextId() {
    const int64_t now_s = options_.now_unix_ms() / 1000 - kIdEpochUnixS;
    const uint32_t from_time = static_cast<uint32_t>(std::clamp<int64_t>(now_s, 1, UINT32_MAX));
    last_id_ = std::max({last_id_ + 1, from_time, max_seen_id_ + 1});
    return last_id_;
  }

  void SeeIds(const fleet::RobotState& state) {
    max_seen_id_ = std::max({max_seen_id_, state.dispatch_id, state.command_id});
  }

  Tracked* TrackedFor(const std::string& robot_id) {
    for (auto& [id, tracked] : tracked_) {
      if (tracked.robot_id == robot_id) return &tracked;
    }
    return nullptr;
  }

  std::string StatusOf(const Robot& robot) {
    if (!robot.alive) return "offline";
    if (TrackedFor(robot.id) != nullptr || (robot.have_state && IsWorking(robot.state.mode))) {
      return "busy";
    }
    return "online";
  }

  std::string BusyDetail(const Robot& robot) {
    if (const Tracked* t = TrackedFor(robot.id)) {
      return " with mission " + std::to_string(t->mission_id);
    }
    if (robot.alive && robot.have_state && IsWorking(robot.state.mode)) {
      return " (it reports " + std::string(fleet::RobotModeName(robot.state.mode)) +
             " on mission " + std::to_string(robot.state.mission_id) + ")";
    }
    return "";
  }

  // The certificate's expiry, from the security folder (file reads: outside mu_).
  void AddCertificate(api::RobotView& view) const {
    if (options_.dds_security_dir.empty()) return;
    StatusOr<std::string> not_after =
        fleet::RobotCertificateNotAfter(options_.dds_security_dir, view.id);
    view.certificate_not_after = not_after.ok() ? *not_after : "";
  }

  api::RobotView View(const Robot& robot) {
    api::RobotView view;
    view.id = robot.id;
    view.status = StatusOf(robot);
    view.last_seen_unix_ms = robot.last_seen_unix_ms;
    const Tracked* tracked = TrackedFor(robot.id);
    view.mission_id = tracked ? tracked->mission_id : robot.state.mission_id;
    view.mode = robot.have_state ? fleet::RobotModeName(robot.state.mode) : "unknown";
    view.progress = robot.state.progress;
    view.x_m = robot.state.x_m;
    view.y_m = robot.state.y_m;
    view.heading_rad = robot.state.heading_rad;
    view.speed_mps = robot.state.speed_mps;
    return view;
  }

  void Persist(Robot& robot) {
    const std::string status = StatusOf(robot);
    storage::RobotRecord record;
    record.id = robot.id;
    record.name = robot.id;
    record.last_seen_unix_ms = robot.last_seen_unix_ms;
    record.state_json = StateJson(robot, status).dump();
    if (Status s = store_.UpsertRobot(record); !s.ok()) {
      Log(LogLevel::kError, "robot_persist_failed",
          {{"robot_id", robot.id}, {"error", s.ToString()}});
    }
    robot.persisted_status = status;
    robot.last_persist = Now();
    robot.dirty = false;
  }

  // Status events (under mu_).
  api::FleetEvent StatusEvent(const Tracked& t) {
    json data = {{"mission_id", t.mission_id},
                 {"run_id", t.run_id > 0 ? json(t.run_id) : json()},
                 {"status", storage::MissionStatusName(t.status)},
                 {"robot_id", t.robot_id.empty() ? json() : json(t.robot_id)},
                 // A completed mission is done whatever the robot has moved on to since.
                 {"progress", t.status == MissionStatus::kCompleted ? 1.0 : t.progress}};
    return {"status", data.dump(), IsTerminal(t.status)};
  }

  void EmitStatus(Tracked& t) {
    t.emitted_progress = t.progress;
    const api::FleetEvent event = StatusEvent(t);
    std::lock_guard<std::mutex> lock(subs_mu_);
    for (auto& [id, subscriber] : subscribers_) {
      if (subscriber.mission_id == t.mission_id) Deliver(subscriber, event);
    }
  }

  // Under subs_mu_.
  static void Deliver(Subscriber& subscriber, const api::FleetEvent& event) {
    if (subscriber.ended) return;
    subscriber.on_event(event);
    if (event.last) subscriber.ended = true;
  }

  // Moves the mission towards `target` in the Store, step by step. When the Store refuses, the
  // stored status is taken over (and followed from there).
  void Advance(Tracked& t, MissionStatus target) {
    while (t.status != target && !IsTerminal(t.status)) {
      const MissionStatus next = NextStep(t.status, target);
      // The run moves, and the mission with it while the run is its current one.
      const Status updated = t.run_id > 0 ? store_.UpdateRunStatus(t.run_id, next).status()
                                          : store_.UpdateMissionStatus(t.mission_id, next).status();
      if (!updated.ok()) {
        Log(LogLevel::kError, "mission_status_failed",
            {{"mission_id", t.mission_id},
             {"run_id", t.run_id},
             {"to", storage::MissionStatusName(next)},
             {"error", updated.ToString()}});
        if (StatusOr<storage::MissionRecord> stored = store_.GetMission(t.mission_id);
            stored.ok()) {
          t.status = stored->status;
        } else {
          t.status = MissionStatus::kAborted;  // deleted underneath us: stop following it
        }
        EmitStatus(t);
        return;
      }
      t.status = next;
      if (IsTerminal(next) && t.run_id > 0 && reports_) reports_->Touch(t.run_id);
      // An ended mission's order must not reach the robot again when it rejoins.
      if (IsTerminal(next) && link_ != nullptr && !t.robot_id.empty()) {
        link_->RetractMission(t.robot_id);
      }
      EmitStatus(t);
      Log(LogLevel::kInfo, "mission_status",
          {{"mission_id", t.mission_id},
           {"run_id", t.run_id},
           {"robot_id", t.robot_id},
           {"status", storage::MissionStatusName(next)}});
    }
  }

  // Applies a robot's report to its tracked mission.
  void Follow(Tracked& t, const fleet::RobotState& s) {
    const bool on_it = s.mission_id == t.mission_id && s.run_id == t.run_id;
    if (t.pause && s.command_id == t.pause->command_id) ConfirmPause(t);
    if (t.cancel && s.command_id == t.cancel->command_id) {
      t.cancel.reset();
      // The robot applied the cancel; a mission that ended otherwise just before keeps that end.
      if (on_it && (s.mode == RobotMode::kCompleted || s.mode == RobotMode::kAborted)) {
        Advance(t, *StatusForMode(s.mode));
      } else {
        Advance(t, MissionStatus::kCancelled);
      }
      return;
    }
    const bool started =
        t.status == MissionStatus::kAccepted || t.status == MissionStatus::kRunning;
    if (started && (!on_it || s.mode == RobotMode::kIdle)) {
      // The robot took the mission and now reports something else: it restarted without it.
      Log(LogLevel::kWarn, "robot_dropped_mission",
          {{"robot_id", t.robot_id}, {"mission_id", t.mission_id}});
      Advance(t, MissionStatus::kAborted);
      return;
    }
    if (!on_it) return;  // still on an older mission or run, or rejected ours
    LogRestarts(t, s);
    std::optional<MissionStatus> target = StatusForMode(s.mode);
    if (!target) return;
    if (t.status == MissionStatus::kDispatched) {
      if (s.dispatch_id != t.dispatch_id && !t.resumed) return;  // an earlier run's report
      t.order.reset();
    }
    t.progress = s.progress;
    if (IsBehind(*target, t.status)) return;
    if (*target != t.status) {
      Advance(t, *target);
    } else if (t.progress - t.emitted_progress >= 0.01) {
      EmitStatus(t);
    }
  }

  // One resumed_after_restart event per step of the robot's restart count; only the last
  // restart's arc length is known.
  void LogRestarts(Tracked& t, const fleet::RobotState& s) {
    while (t.restarts_seen < s.restart_count) {
      ++t.restarts_seen;
      const bool last = t.restarts_seen == s.restart_count;
      Record(t, storage::MissionEventKind::kResumedAfterRestart,
             last ? std::optional<double>(s.resumed_at_s_m) : std::nullopt);
    }
  }

  // The robot of a tracked run was seen (alive or a state): the run is its own again.
  void RobotBack(Tracked& t) {
    t.lost_deadline.reset();
    if (!t.link_lost) return;
    t.link_lost = false;
    Record(t, storage::MissionEventKind::kLinkRestored);
    t.next_send = {};  // an unconfirmed order or command goes out at once
  }

  void ApplyState(const Inbox::Item& item) {
    const fleet::RobotState& s = item.state;
    if (s.robot_id.empty()) return;
    Robot& robot = robots_[s.robot_id];
    robot.id = s.robot_id;
    robot.alive = true;  // a state sample comes from a live writer
    robot.have_state = true;
    robot.state = s;
    robot.last_seen_unix_ms = item.at_unix_ms;
    robot.dirty = true;
    SeeIds(s);
    if (Tracked* t = TrackedFor(s.robot_id)) {
      RobotBack(*t);
      Follow(*t, s);
      if (IsTerminal(t->status)) tracked_.erase(t->mission_id);
    } else if (IsWorking(s.mode)) {
      auto lost = lost_missions_.find(s.robot_id);
      if (lost != lost_missions_.end() && lost->second == s.mission_id) {
        Log(LogLevel::kWarn, "robot_still_running_aborted_mission",
            {{"robot_id", s.robot_id}, {"mission_id", s.mission_id}});
        lost_missions_.erase(lost);
      }
    }
    if (StatusOf(robot) != robot.persisted_status) Persist(robot);
  }

  void ApplyAlive(const Inbox::Item& item) {
    Robot& robot = robots_[item.robot_id];
    robot.id = item.robot_id;
    robot.alive = item.alive;
    robot.dirty = true;
    if (item.alive) {
      robot.last_seen_unix_ms = item.at_unix_ms;
      if (Tracked* t = TrackedFor(item.robot_id)) RobotBack(*t);
      Log(LogLevel::kInfo, "robot_online", {{"robot_id", item.robot_id}});
    } else {
      Log(LogLevel::kWarn, "robot_offline", {{"robot_id", item.robot_id}});
      if (Tracked* t = TrackedFor(item.robot_id)) LinkLost(*t);
    }
    if (StatusOf(robot) != robot.persisted_status) Persist(robot);
  }

  // The run waits for its robot for the grace; the pause wish and any command stay pending.
  void LinkLost(Tracked& t) {
    t.lost_deadline = Now() + Seconds(options_.robot_lost_grace_s);
    Log(LogLevel::kWarn, "robot_link_lost",
        {{"robot_id", t.robot_id},
         {"mission_id", t.mission_id},
         {"grace_s", options_.robot_lost_grace_s}});
    if (t.link_lost) return;  // logged already (before a restart of furrowd)
    t.link_lost = true;
    Record(t, storage::MissionEventKind::kLinkLost);
  }

  void AbortLost(Tracked& t, std::string_view why) {
    Log(LogLevel::kWarn, why, {{"robot_id", t.robot_id}, {"mission_id", t.mission_id}});
    lost_missions_[t.robot_id] = t.mission_id;
    Advance(t, MissionStatus::kAborted);
    tracked_.erase(t.mission_id);
  }

  // Sends the unacknowledged order or command when it is due (only to a live robot: DDS would
  // not reach it otherwise, and transient-local delivers the last one on rediscovery).
  void SendDue(Tracked& t, SteadyClock::time_point now) {
    if (now < t.next_send || link_ == nullptr) return;
    auto robot = robots_.find(t.robot_id);
    if (robot == robots_.end() || !robot->second.alive) return;
    Status sent = Status::Ok();
    if (t.cancel) {
      sent = link_->SendCommand(*t.cancel);
    } else if (t.order) {
      sent = link_->SendMission(*t.order);
    } else if (t.pause) {
      sent = link_->SendCommand(*t.pause);
    } else {
      return;
    }
    if (!sent.ok()) {
      Log(LogLevel::kError, "fleet_send_failed",
          {{"mission_id", t.mission_id}, {"error", sent.ToString()}});
    }
    t.next_send = now + Seconds(options_.dispatch_resend_s);
  }

  void Tick(SteadyClock::time_point now) {
    std::vector<int64_t> expired;
    for (auto& [id, t] : tracked_) {
      if (t.lost_deadline && now >= *t.lost_deadline) expired.push_back(id);
    }
    for (int64_t id : expired) {
      Tracked& t = tracked_.at(id);
      AbortLost(t, t.link_lost ? "robot_lost" : "robot_not_seen_after_restart");
    }
    for (auto& [id, t] : tracked_) SendDue(t, now);
    for (auto& [id, robot] : robots_) {
      if (robot.dirty && now - robot.last_persist >= Seconds(options_.persist_interval_s)) {
        Persist(robot);
      }
    }
  }

  // Acknowledges stored telemetry (outside mu_: only Store reads and the link).
  void SendAcks(std::set<int64_t>& due, const std::map<int64_t, Inbox::Sender>& run_senders,
                SteadyClock::time_point now) {
    for (auto it = due.begin(); it != due.end();) {
      SteadyClock::time_point& next = next_ack_[*it];
      if (now < next) {
        ++it;
        continue;
      }
      next = now + Seconds(options_.ack_interval_s);
      const int64_t run_id = *it;
      it = due.erase(it);
      auto sender = run_senders.find(run_id);
      if (sender == run_senders.end()) continue;
      StatusOr<storage::TelemetrySummary> summary = store_.SummarizeTelemetry(run_id);
      if (!summary.ok() || summary->contiguous_seq < 0) continue;
      std::lock_guard<std::mutex> lock(mu_);
      if (link_ == nullptr) return;
      Status sent = link_->SendAck(
          {sender->second.robot_id, sender->second.mission_id, run_id, summary->contiguous_seq});
      if (!sent.ok()) {
        Log(LogLevel::kError, "fleet_ack_failed",
            {{"mission_id", sender->second.mission_id},
             {"run_id", run_id},
             {"error", sent.ToString()}});
      }
    }
  }

  void Run() {
    std::set<int64_t> acks_due;
    std::map<int64_t, Inbox::Sender> run_senders;
    for (;;) {
      std::deque<Inbox::Item> items;
      {
        std::unique_lock<std::mutex> lock(inbox_->mu);
        inbox_->cv.wait_for(lock, kTick, [&] {
          return inbox_->stopped || !inbox_->items.empty() || !inbox_->committed.empty();
        });
        if (inbox_->stopped) return;
        items.swap(inbox_->items);
        acks_due.insert(inbox_->committed.begin(), inbox_->committed.end());
        inbox_->committed.clear();
        if (!acks_due.empty()) run_senders = inbox_->run_senders;
      }
      const SteadyClock::time_point now = Now();
      {
        std::lock_guard<std::mutex> lock(mu_);
        for (const Inbox::Item& item : items) {
          if (item.is_state) {
            ApplyState(item);
          } else {
            ApplyAlive(item);
          }
        }
        Tick(now);
      }
      SendAcks(acks_due, run_senders, now);
    }
  }

  void SetOwner(int64_t run_id, int64_t mission_id, const std::string& robot_id) {
    std::lock_guard<std::mutex> lock(owners_mu_);
    owners_[run_id] = {robot_id, mission_id};
  }

  // A robot may write telemetry only into a run dispatched to it: DDS permissions keep it to
  // its own partition, not to its own runs. A known run is stored whether or not it is still
  // its mission's current one (the tail of a run cancelled just before a new dispatch); an
  // unknown run, or one of another mission, is not. Unacknowledged, a rejected batch is the
  // sender's to drop; it is logged once per robot and run.
  bool SentByItsRobot(const fleet::TelemetryBatch& batch) {
    std::lock_guard<std::mutex> lock(owners_mu_);
    auto owner = owners_.find(batch.run_id);
    if (owner == owners_.end()) {
      // Not dispatched by this process: an ended run's tail, re-sent after a restart.
      StatusOr<storage::RunRecord> run = store_.GetRun(batch.run_id);
      if (run.ok()) {
        owner = owners_.emplace(batch.run_id, Owner{run->robot_id, run->mission_id}).first;
      }
    }
    if (owner != owners_.end() && !owner->second.robot_id.empty() &&
        owner->second.robot_id == batch.robot_id && owner->second.mission_id == batch.mission_id) {
      return true;
    }
    if (rejected_.emplace(batch.robot_id, batch.run_id).second) {
      Log(LogLevel::kWarn, "telemetry_rejected",
          {{"robot_id", batch.robot_id},
           {"mission_id", batch.mission_id},
           {"run_id", batch.run_id},
           {"owner", owner == owners_.end() ? json() : json(owner->second.robot_id)}});
    }
    return false;
  }

  void OnTelemetry(const fleet::TelemetryBatch& batch) {
    if (batch.samples.empty() || !SentByItsRobot(batch)) return;
    {
      std::lock_guard<std::mutex> lock(inbox_->mu);
      if (inbox_->stopped) return;
      inbox_->run_senders[batch.run_id] = {batch.robot_id, batch.mission_id};
    }
    std::vector<storage::TelemetryRow> rows;
    rows.reserve(batch.samples.size());
    for (const fleet::TelemetrySample& s : batch.samples) {
      rows.push_back({batch.mission_id, s.seq, s.t_s, s.x_m, s.y_m, s.heading_rad, s.speed_mps,
                      s.lateral_error_m, s.heading_error_rad, s.segment, s.path_s_m, batch.run_id});
    }
    store_.telemetry_writer().Enqueue(std::move(rows));

    std::lock_guard<std::mutex> lock(subs_mu_);
    for (auto& [id, subscriber] : subscribers_) {
      if (subscriber.mission_id != batch.mission_id || subscriber.ended) continue;
      for (const fleet::TelemetrySample& s : batch.samples) {
        if (s.t_s < subscriber.next_t_s) continue;
        subscriber.next_t_s = s.t_s + subscriber.min_period_s;
        json data = {{"mission_id", batch.mission_id},
                     {"run_id", batch.run_id},
                     {"robot_id", batch.robot_id},
                     {"seq", s.seq},
                     {"t_s", s.t_s},
                     {"x_m", s.x_m},
                     {"y_m", s.y_m},
                     {"heading_rad", s.heading_rad},
                     {"speed_mps", s.speed_mps},
                     {"lateral_error_m", s.lateral_error_m},
                     {"heading_error_rad", s.heading_error_rad},
                     {"segment", s.segment},
                     {"path_s_m", s.path_s_m}};
        subscriber.on_event({"telemetry", data.dump(), false});
      }
    }
  }

  const FleetManagerOptions options_;
  storage::Store& store_;
  const std::shared_ptr<Inbox> inbox_;
  std::thread worker_;
  std::mutex stop_mu_;
  // Set by Start(); shared with the writer's commit callback, which may outlive a Stop().
  std::shared_ptr<RunReports> reports_;

  std::mutex mu_;  // everything below until subs_mu_; taken before subs_mu_
  bool stopped_ = false;
  fleet::FleetLink* link_ = nullptr;
  std::map<std::string, Robot> robots_;
  std::map<int64_t, Tracked> tracked_;
  std::map<std::string, int64_t> lost_missions_;  // robot -> the mission aborted when it was lost
  uint32_t last_id_ = 0;
  uint32_t max_seen_id_ = 0;

  std::mutex subs_mu_;
  uint64_t next_subscriber_id_ = 1;
  std::map<uint64_t, Subscriber> subscribers_;

  std::map<int64_t, SteadyClock::time_point> next_ack_;  // worker thread only

  struct Owner {
    std::string robot_id;  // the robot the run was dispatched to
    int64_t mission_id = 0;
  };
  std::mutex owners_mu_;                                // taken alone or after mu_
  std::map<int64_t, Owner> owners_;                     // run -> robot dispatched to
  std::set<std::pair<std::string, int64_t>> rejected_;  // (robot, run) logged as rejected
};

SubscriptionImpl::~SubscriptionImpl() {
  manager_->Unsubscribe(id_);
}

}  // namespace

StatusOr<std::unique_ptr<FleetManager>> FleetManager::Create(const FleetManagerOptions& options) {
  if (options.store == nullptr) return Status::InvalidArgument("FleetManager needs a store");
  if (!(options.dispatch_resend_s > 0) || !(options.persist_interval_s > 0) ||
      !(options.robot_lost_grace_s >= 0) || !options.steady_now) {
    return Status::InvalidArgument(
        "dispatch_resend_s and persist_interval_s must be positive, robot_lost_grace_s not "
        "negative, and steady_now set");
  }
  if (!(options.resume_overlap_m >= 0) || !std::isfinite(options.resume_overlap_m)) {
    return Status::InvalidArgument("resume_overlap_m must be a finite number of metres, 0 or more");
  }
  auto manager = std::make_unique<Manager>(options);
  if (Status status = manager->Load(); !status.ok()) return status;
  return std::unique_ptr<FleetManager>(std::move(manager));
}

}  // namespace furrow::server
