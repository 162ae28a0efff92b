// FleetLink: furrowd's end of the fleet link over Fast DDS.
//
// Contract:
//  - Create() makes one participant (DdsOptions) with the topics of dds/idl/furrow_fleet.idl:
//      furrow/missions, furrow/commands, furrow/telemetry_acks (furrowd -> robot): reliable,
//        transient-local, keep-last 1 per instance, keyed by robot id; written through one
//        publisher per robot whose partition is "robot.<id>" (so that access control can
//        grant each robot its own partition only);
//      furrow/robot_state (robot -> furrowd): reliable, transient-local, keep-last 1, keyed by
//        robot id, automatic liveliness with DdsOptions::liveliness_lease_s;
//      furrow/telemetry (robot -> furrowd): reliable, volatile, keep-last 64 batches.
//    furrowd's readers use partition "robot.*".
//  - A robot speaks only for itself: a state or telemetry sample is passed on only when its
//    writer publishes in exactly one partition, "robot.<the sample's robot id>" (the writer's
//    partitions as discovery announced them). Other samples are dropped and reported to
//    on_rejected (the first from each writer and topic, then every 100th). With DDS Security
//    (DdsOptions::security_dir) the permissions hold each robot to its own partition, so no
//    authenticated robot can publish for another.
//  - DDS Security identity: DdsOptions::security_identity, "furrowd" when empty.
//  - Callbacks run on Fast DDS listener threads, one at a time per topic; they must be quick
//    and must not call back into the link's destructor.
//  - Send*() return at once (kInternal when the write fails); delivery is not guaranteed to
//    a robot that is not matched yet: the caller re-sends until the robot's state echoes the
//    dispatch or command id (transient-local alone can miss late joiners, Fast-DDS #3822).
//  - on_robot_alive(robot_id, false) comes within the lease after a robot's process dies or
//    loses the link; (robot_id, true) when it (re)appears.
//  - Reload() deletes the participant and makes it again from DdsOptions, reading the security
//    folder's files anew (a revocation list, re-signed permissions): every session
//    authenticated before ends, so a robot whose certificate was revoked since is refused from
//    then on. The other robots authenticate again and keep their status: a robot alive before
//    is not reported offline unless it has not returned kRejoinAfterReloadS after the reload
//    (nor online again when it returns). Send*() wait while it runs. When the new participant
//    cannot be made (the error of Create()), the link has none and Send*() fail until a
//    Reload() succeeds.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "dds/participant.h"
#include "dds/types.h"
#include "engine/status.h"

namespace furrow::fleet {

// A robot state or telemetry sample dropped because its robot id is not that of its writer's
// partition.
struct RejectedSample {
  std::string topic;              // "furrow/robot_state" or "furrow/telemetry"
  std::string claimed_robot_id;   // the robot id in the sample
  std::string writer_partitions;  // the writer's partitions, comma-separated
  int64_t rejected_count = 0;     // samples dropped from this writer on this topic so far
};

// How long robots get after FleetLink::Reload() to authenticate with the new participant and
// match again before they are reported offline: several discovery announcements (1 s apart on
// the loopback profile) and PKI-DH handshake retries.
inline constexpr double kRejoinAfterReloadS = 10;

struct FleetLinkCallbacks {
  std::function<void(const RobotState&)> on_state;
  std::function<void(const std::string& robot_id, bool alive)> on_robot_alive;
  std::function<void(const TelemetryBatch&)> on_telemetry;
  std::function<void(const RejectedSample&)> on_rejected;
};

class FleetLink {
 public:
  static StatusOr<std::unique_ptr<FleetLink>> Create(const DdsOptions& options,
                                                     FleetLinkCallbacks callbacks);
  virtual ~FleetLink() = default;

  virtual Status SendMission(const MissionOrder& order) = 0;
  // Disposes the robot's last order, so that a robot (re)joining later is not handed a mission
  // that has ended. No-op for a robot never sent one.
  virtual Status RetractMission(const std::string& robot_id) = 0;
  virtual Status SendCommand(const Command& command) = 0;
  virtual Status SendAck(const TelemetryAck& ack) = 0;
  virtual Status Reload() = 0;
};

}  // namespace furrow::fleet
