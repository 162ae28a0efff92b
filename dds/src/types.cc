#include "dds/types.h"

namespace furrow::fleet {

const char* CommandKindName(CommandKind kind) {
  switch (kind) {
    case CommandKind::kCancel:
      return "cancel";
    case CommandKind::kPause:
      return "pause";
    case CommandKind::kResume:
      return "resume";
  }
  return "unknown";
}

const char* RobotModeName(RobotMode mode) {
  switch (mode) {
    case RobotMode::kIdle:
      return "idle";
    case RobotMode::kAccepted:
      return "accepted";
    case RobotMode::kRunning:
      return "running";
    case RobotMode::kPaused:
      return "paused";
    case RobotMode::kCompleted:
      return "completed";
    case RobotMode::kAborted:
      return "aborted";
    case RobotMode::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

}  // namespace furrow::fleet
