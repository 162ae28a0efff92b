// Conversions between the plain fleet types (dds/types.h) and the fastddsgen types of
// dds/idl/furrow_fleet.idl.
//
// Contract: ToMsg/FromMsg copy every field exactly (doubles bit for bit). FromMsg rejects enum
// values outside the plain enums (a peer built from another IDL version) with kInvalidArgument
// and leaves *out unspecified.
#pragma once

#include "dds/types.h"
#include "engine/status.h"
#include "furrow_fleet.h"

namespace furrow::fleet {

msg::MissionOrder ToMsg(const MissionOrder& order);
msg::Command ToMsg(const Command& command);
msg::RobotState ToMsg(const RobotState& state);
msg::TelemetrySample ToMsg(const TelemetrySample& sample);
msg::TelemetryBatch ToMsg(const TelemetryBatch& batch);
msg::TelemetryAck ToMsg(const TelemetryAck& ack);

Status FromMsg(const msg::MissionOrder& in, MissionOrder* out);
Status FromMsg(const msg::Command& in, Command* out);
Status FromMsg(const msg::RobotState& in, RobotState* out);
Status FromMsg(const msg::TelemetryBatch& in, TelemetryBatch* out);
Status FromMsg(const msg::TelemetryAck& in, TelemetryAck* out);

}  // namespace furrow::fleet
