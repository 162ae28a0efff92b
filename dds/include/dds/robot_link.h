// RobotLink: a robot's end of the fleet link (used by furrow-agent).
//
// Contract:
//  - Create() makes one participant with the topics of fleet_link.h, in partition
//    "robot.<robot_id>"; it hears only the missions, commands and acks keyed by its own id.
//    DDS Security identity: DdsOptions::security_identity, "robot.<robot_id>" when empty (the
//    permissions let that identity read and write in its own partition only).
//  - on_mission / on_command run on Fast DDS listener threads (quick; no re-entry into the
//    link's destructor). The same order may arrive more than once (furrowd re-sends until the
//    state echoes it): the agent de-duplicates by dispatch_id / command_id.
//  - PublishState() writes the robot's state (keep-last 1; asserting liveliness).
//  - SendTelemetry() writes a batch and keeps its samples until furrowd acknowledges them
//    (TelemetryAck of the batch's run: every seq <= acked_seq stored). At most
//    `max_unacked_samples` are kept (oldest dropped first, counted in dropped_samples()); when
//    furrowd's telemetry reader (re)appears — after a furrowd restart or a network cut — every kept
//    sample is sent again (on every new match, also when an old furrowd reader is not yet timed
//    out). Kept samples still unacknowledged `resend_after_s` after their last send are sent again
//    too, which repairs batches lost from the writer's keep-last history under load. Re-sends run
//    on the link's own thread, paced by the readers' acknowledgements.
//  - link_up() is true while a furrowd reader is matched; seconds_since_link_up() says how long
//    it has been lost (0 while up), for the agent's link-loss safety rule.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dds/participant.h"
#include "dds/types.h"
#include "engine/status.h"

namespace furrow::fleet {

struct RobotLinkCallbacks {
  std::function<void(const MissionOrder&)> on_mission;
  std::function<void(const Command&)> on_command;
};

struct RobotLinkOptions {
  std::string robot_id;
  DdsOptions dds;
  std::size_t max_unacked_samples = 200000;  // about 67 min at 50 Hz
  double resend_after_s = 5.0;
};

class RobotLink {
 public:
  static StatusOr<std::unique_ptr<RobotLink>> Create(const RobotLinkOptions& options,
                                                     RobotLinkCallbacks callbacks);
  virtual ~RobotLink() = default;

  virtual Status PublishState(const RobotState& state) = 0;
  virtual Status SendTelemetry(int64_t mission_id, int64_t run_id,
                               std::vector<TelemetrySample> samples) = 0;

  virtual bool link_up() const = 0;
  virtual double seconds_since_link_up() const = 0;
  virtual std::size_t unacked_samples() const = 0;
  virtual int64_t dropped_samples() const = 0;
};

}  // namespace furrow::fleet
