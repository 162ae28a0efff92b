// The agent's progress file: what a restarted furrow-agent needs to go on with the run it was
// driving — which run, which path (a hash of the order that built it), how far along and
// whether it was paused.
//
// Contract:
//  - WriteProgressFile() replaces the file atomically: the JSON goes to "<path>.tmp", is
//    fsync'ed, renamed over <path>, and the directory is fsync'ed, so after a crash at any
//    point the file is either the previous version or the new one, whole.
//  - ReadProgressFile(): kNotFound when there is no file; kInvalidArgument with the reason
//    ("truncated or not JSON", "format version 2, this agent reads 1", "<member> missing or
//    not a <type>") for anything else that is not a whole progress file of this version.
//  - RemoveProgressFile() removes it (no file is fine) and fsyncs the directory.
//  - OrderPathHash() is a 64-bit FNV-1a over what builds the path (segments, robot limits,
//    sample step, bit for bit), so an order for the same mission but another path is told apart.
#pragma once

#include <cstdint>
#include <string>

#include "dds/types.h"
#include "engine/status.h"

namespace furrow::agent {

struct AgentProgress {
  static constexpr int kFormatVersion = 1;

  std::string robot_id;
  int64_t mission_id = 0;
  int64_t run_id = 0;  // furrowd's run of the mission: the key of its telemetry
  uint32_t dispatch_id = 0;
  uint64_t path_hash = 0;
  double path_s_m = 0;        // the tracker's reference arc length
  int64_t last_seq = -1;      // last telemetry seq produced
  int64_t steps = 0;          // control periods of mission time driven
  double mission_time_s = 0;  // steps x period
  double progress = 0;
  bool paused = false;  // by command
  // Times an agent went on with this run from the file; optional in the file (0 when absent,
  // as in files written before it was kept).
  uint32_t restart_count = 0;
};

Status WriteProgressFile(const std::string& path, const AgentProgress& progress);
StatusOr<AgentProgress> ReadProgressFile(const std::string& path);
Status RemoveProgressFile(const std::string& path);

uint64_t OrderPathHash(const fleet::MissionOrder& order);

}  // namespace furrow::agent
