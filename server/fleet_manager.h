// FleetManager: furrowd's fleet logic — robots, dispatch and cancel, mission status from the
// robots' reports, telemetry ingest and acknowledgement — over a Store and a FleetLink. It
// implements api::Fleet for the HTTP handlers.
//
// Contract:
//  - Create() loads the robots the Store knows (all offline until they report) and the missions
//    that are active in the Store (dispatched, accepted, running), which it resumes: it waits for
//    their robots' state (transient-local, so it arrives soon after discovery) and follows it; a
//    resumed mission still `dispatched` gets its order again. A resumed mission whose robot is
//    not seen within robot_lost_grace_s of the start is aborted (the full grace, whatever part
//    of it had passed before the restart).
//  - LinkCallbacks() are what FleetLink::Create() needs; they only queue (states, liveliness)
//    or enqueue to the telemetry writer and feed subscribers, so DDS listener threads never
//    wait for the database. Start(link) begins the worker thread that applies the queue, writes
//    the Store and re-sends unacknowledged orders and commands every dispatch_resend_s.
//  - Mission status follows the robot: dispatched -> accepted when the state echoes the order's
//    dispatch_id; running, completed, aborted, cancelled from the robot's mode for that mission
//    (intermediate steps are written when the robot skipped them). A robot that loses
//    liveliness goes offline at once; its active mission keeps its status, with a `link_lost`
//    event, for robot_lost_grace_s: seen again within it, the mission goes on (`link_restored`,
//    then unconfirmed commands are sent again); not seen, the mission is aborted. If it comes
//    back later still running that mission, the mission stays aborted (logged).
//  - A robot whose restart_count for the tracked run grows has a `resumed_after_restart` event
//    logged per step, the last one at its resumed_at_s_m.
//  - Dispatch ids and command ids grow across restarts: each is max(previous + 1, seconds since
//    2020-01-01, highest id seen in any robot's state + 1).
//  - Robots are persisted (Store::UpsertRobot) on every status change and at most once per
//    persist_interval_s otherwise.
//  - Each dispatch is a run (Store::CreateRun); orders, robot states and telemetry carry its id.
//    Telemetry of a known run is stored under that run even when the run is no longer its
//    mission's current one (a late sample of a just-cancelled run); telemetry of an unknown run,
//    or of a run dispatched to another robot, is dropped (logged once per robot and run).
//  - Telemetry acks: after the writer commits rows of a run, the worker reads the run's
//    contiguous seq and sends it to the robot (at most once per ack_interval_s per run).
//  - ResumeRun() (api/fleet.h) starts a new run of a mission whose latest run was aborted or
//    cancelled, from that run's last confirmed path position less resume_overlap_m (so the
//    stretch around the stop is driven twice rather than left unseeded), on the same robot;
//    the order carries the start (MissionOrder::start_s_m), here and when re-built at restart.
//  - A run that ends has its report computed and kept (RunReports, report_settle_s after its
//    end or its last stored sample).
//  - Stop() ends the worker and makes later link callbacks no-ops; call it before destroying the
//    link, and destroy the manager after the link. Every public method is thread-safe.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "api/fleet.h"
#include "dds/fleet_link.h"
#include "engine/status.h"
#include "server/log.h"
#include "storage/store.h"

namespace furrow::server {

struct FleetManagerOptions {
  storage::Store* store = nullptr;  // not owned; must outlive the manager
  Logger* logger = nullptr;         // not owned; null: no logs
  double dispatch_resend_s = 1;
  double persist_interval_s = 1;
  double ack_interval_s = 0.2;
  // How long a robot that went offline (or, after a restart of furrowd, has not been seen yet)
  // keeps its active run before the run is aborted (docs/runs.md says why a minute).
  double robot_lost_grace_s = 60;
  double report_settle_s = 1;
  // How far before a run's last confirmed path position a resumed run starts, metres.
  double resume_overlap_m = 0.5;
  // The DDS Security folder ("" = off): robot views then carry their certificate's expiry,
  // read from the folder on each request (so enroll and revoke show without a reload).
  std::string dds_security_dir;
  storage::UnixMsClock now_unix_ms = storage::SystemUnixMsClock();
  // The clock of deadlines and re-sends (grace, dispatch_resend_s); tests move it ahead.
  std::function<std::chrono::steady_clock::time_point()> steady_now =
      std::chrono::steady_clock::now;
};

class FleetManager : public api::Fleet {
 public:
  static StatusOr<std::unique_ptr<FleetManager>> Create(const FleetManagerOptions& options);

  virtual fleet::FleetLinkCallbacks LinkCallbacks() = 0;
  // `link` is not owned and must stay alive until Stop() returns.
  virtual void Start(fleet::FleetLink* link) = 0;
  virtual void Stop() = 0;
};

}  // namespace furrow::server
