// Fleet: what the v1 handlers need from furrowd's fleet manager (robots, dispatch, cancel,
// live events), so that api/ knows nothing of DDS.
//
// Contract: every method is thread-safe and never throws. Dispatch() and Cancel() check the
// request against the stored mission and the known robots, change the mission's status in the
// Store in one transaction, and hand the order to the link (re-sent until the robot echoes it).
// Errors: kNotFound (unknown mission, or a robot furrowd has never seen), kFailedPrecondition
// (robot offline or busy; mission not in a dispatchable / cancellable state), kInternal.
// Pause() and Resume() ask an active mission's robot to pause or go on: the wish is stored as
// a mission event (pause_requested, resume_requested) at once, the command is re-sent until
// the robot confirms (paused, resumed) — also after the robot was offline or furrowd restarted.
// Asking for the state already asked for is a no-op (idempotent). kFailedPrecondition: the
// mission has no run (never dispatched), its run ended (completed, aborted, cancelled), or it
// is being cancelled.
// ResumeRun() resumes a mission whose latest run was aborted or cancelled: a new run of the
// mission, resumed from that one, dispatched to the same robot and starting at `from_s_m` or,
// without it, at that run's last confirmed path position (its largest stored path_s_m) less the
// resume overlap, clamped at 0 (at the run's own start when it confirmed none). It returns the
// new run's id. kFailedPrecondition: the mission has no run, its latest run is completed or
// still active, `robot_id` is not the run's robot, the robot is offline or busy (nothing is
// written then); kInvalidArgument located at the parameter "from_s_m": a start beyond the
// path's length.
// Subscribe() calls `on_event` from the fleet manager's threads for every status change of the
// mission and for its telemetry, downsampled to at most `max_telemetry_hz` samples per second
// of mission time, and for each mission event ("lifecycle"). The first event is the mission's
// current status; a status event with `last` set (completed, aborted, cancelled) is the final one.
// The subscription ends when the returned handle is destroyed; after the destructor returns,
// `on_event` is not running and will not run.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/status.h"

namespace furrow::api {

struct RobotView {
  std::string id;
  std::string status;  // "online" (idle), "busy", "offline"
  int64_t last_seen_unix_ms = 0;
  int64_t mission_id = 0;  // current (or last) mission, 0 if none
  std::string mode;        // the robot's own report: idle, accepted, running, ...
  double progress = 0;     // 0..1 of the current mission's path
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 0;
  // With DDS Security only: the expiry of the robot's certificate in the security folder
  // (ISO 8601 UTC), "" when the folder holds none (never enrolled, or revoked).
  std::optional<std::string> certificate_not_after;
};

// One server-sent event: `event` is "status", "telemetry" or "lifecycle"; `data_json` a JSON
// object.
struct FleetEvent {
  std::string event;
  std::string data_json;
  bool last = false;  // a terminal status: the subscription sends nothing after it
};

// What ResumeRun() starts from.
struct RunResume {
  std::optional<double> from_s_m;  // none: the run's last confirmed position less the overlap
  std::string robot_id;            // "" = the run's robot
};

class Fleet {
 public:
  virtual ~Fleet() = default;
  virtual Status Dispatch(int64_t mission_id, const std::string& robot_id) = 0;
  virtual Status Cancel(int64_t mission_id) = 0;
  virtual Status Pause(int64_t mission_id) = 0;
  virtual Status Resume(int64_t mission_id) = 0;
  virtual StatusOr<int64_t> ResumeRun(int64_t mission_id, const RunResume& resume) = 0;
  virtual std::vector<RobotView> ListRobots() = 0;
  virtual StatusOr<RobotView> GetRobot(const std::string& robot_id) = 0;

  class Subscription {
   public:
    virtual ~Subscription() = default;
  };
  virtual std::unique_ptr<Subscription> Subscribe(
      int64_t mission_id, double max_telemetry_hz,
      std::function<void(const FleetEvent&)> on_event) = 0;
};

}  // namespace furrow::api
