// The fleet link's messages as plain C++ values, free of generated DDS code, so that furrowd's
// fleet logic and the agent's control loop never include Fast DDS headers.
//
// Contract: these mirror the IDL types in dds/idl/furrow_fleet.idl one to one; the links convert
// at their border. A mission travels as its typed segments plus the parameters the agent needs
// to sample it (furrow::SamplePath(segments, robot, sample_step_m) rebuilds the path and speed
// profile exactly), never as its thousands of samples.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/mission.h"
#include "engine/robot.h"

namespace furrow::fleet {

struct MissionOrder {
  std::string robot_id;
  int64_t mission_id = 0;
  int64_t run_id = 0;  // furrowd's run of the mission this order starts
  // Grows with every dispatch (and re-dispatch) furrowd makes; the robot echoes the one it
  // works on in its state, which is the acknowledgement.
  uint32_t dispatch_id = 0;
  std::vector<Segment> segments;
  RobotParams robot;
  double sample_step_m = 0.1;
  // Arc length along the path the run starts at: 0, or where a resumed run goes on from.
  double start_s_m = 0;
};

enum class CommandKind { kCancel, kPause, kResume };
const char* CommandKindName(CommandKind kind);

struct Command {
  std::string robot_id;
  uint32_t command_id = 0;  // grows per robot; echoed in the state once applied
  int64_t mission_id = 0;
  CommandKind kind = CommandKind::kCancel;
};

// What the robot is doing, as it reports it.
enum class RobotMode { kIdle, kAccepted, kRunning, kPaused, kCompleted, kAborted, kCancelled };
const char* RobotModeName(RobotMode mode);

struct RobotState {
  std::string robot_id;
  int64_t mission_id = 0;    // the mission worked on or last finished, 0 if none
  int64_t run_id = 0;        // its run (the order's run_id), 0 if none
  uint32_t dispatch_id = 0;  // echo of the MissionOrder accepted
  uint32_t command_id = 0;   // echo of the last Command applied
  RobotMode mode = RobotMode::kIdle;
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 0;
  double progress = 0;    // share of the path length done, 0..1
  int64_t last_seq = -1;  // last telemetry seq produced for run_id
  std::string detail;     // why a mission aborted, "" otherwise
  double mission_time_s = 0;
  // Times the agent restarted and went on with this run from its progress file, and the arc
  // length the last of those restarts went on from (0 while there was none).
  uint32_t restart_count = 0;
  double resumed_at_s_m = 0;
};

struct TelemetrySample {
  int64_t seq = 0;  // per run, from 0, no gaps as produced
  double t_s = 0;   // mission time
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 0;
  double lateral_error_m = 0, heading_error_rad = 0;
  int segment = 0;
  double path_s_m = 0;  // arc length of the tracker's reference along the mission path
};

struct TelemetryBatch {
  std::string robot_id;
  int64_t mission_id = 0;
  int64_t run_id = 0;
  std::vector<TelemetrySample> samples;  // ascending seq
};

// furrowd's acknowledgement: every seq in [0, acked_seq] of the run is stored.
struct TelemetryAck {
  std::string robot_id;
  int64_t mission_id = 0;
  int64_t run_id = 0;
  int64_t acked_seq = -1;
};

}  // namespace furrow::fleet
