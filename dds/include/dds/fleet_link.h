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
//  - Callbacks run on Fast DDS listener threads, one at a time per topic; they must be quick
//    and must not call back into the link's destructor.
//  - Send*() return at once (kInternal when the write fails); delivery is not guaranteed to
//    a robot that is not matched yet: the caller re-sends until the robot's state echoes the
//    dispatch or command id (transient-local alone can miss late joiners, Fast-DDS #3822).
//  - on_robot_alive(robot_id, false) comes within the lease after a robot's process dies or
//    loses the link; (robot_id, true) when it (re)appears.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "dds/participant.h"
#include "dds/types.h"
#include "engine/status.h"

namespace furrow::fleet {

struct FleetLinkCallbacks {
  std::function<void(const RobotState&)> on_state;
  std::function<void(const std::string& robot_id, bool alive)> on_robot_alive;
  std::function<void(const TelemetryBatch&)> on_telemetry;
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
};

}  // namespace furrow::fleet
