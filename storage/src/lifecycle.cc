// The free functions of store.h: the clock, mission lifecycle and role names.
#include <chrono>

#include "storage/store.h"

namespace furrow::storage {
namespace {

constexpr MissionStatus kStatuses[] = {
    MissionStatus::kPlanned,   MissionStatus::kDispatched, MissionStatus::kAccepted,
    MissionStatus::kRunning,   MissionStatus::kCompleted,  MissionStatus::kAborted,
    MissionStatus::kCancelled,
};
constexpr Role kRoles[] = {Role::kViewer, Role::kOperator, Role::kAdmin};

}  // namespace

UnixMsClock SystemUnixMsClock() {
  return [] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
}

const char* MissionStatusName(MissionStatus status) {
  switch (status) {
    case MissionStatus::kPlanned:
      return "planned";
    case MissionStatus::kDispatched:
      return "dispatched";
    case MissionStatus::kAccepted:
      return "accepted";
    case MissionStatus::kRunning:
      return "running";
    case MissionStatus::kCompleted:
      return "completed";
    case MissionStatus::kAborted:
      return "aborted";
    case MissionStatus::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

std::optional<MissionStatus> ParseMissionStatus(std::string_view name) {
  for (MissionStatus status : kStatuses) {
    if (name == MissionStatusName(status)) return status;
  }
  return std::nullopt;
}

const char* MissionEventKindName(MissionEventKind kind) {
  switch (kind) {
    case MissionEventKind::kDispatched:
      return "dispatched";
    case MissionEventKind::kPauseRequested:
      return "pause_requested";
    case MissionEventKind::kResumeRequested:
      return "resume_requested";
    case MissionEventKind::kPaused:
      return "paused";
    case MissionEventKind::kResumed:
      return "resumed";
    case MissionEventKind::kResumedAfterRestart:
      return "resumed_after_restart";
    case MissionEventKind::kLinkLost:
      return "link_lost";
    case MissionEventKind::kLinkRestored:
      return "link_restored";
  }
  return "unknown";
}

std::optional<MissionEventKind> ParseMissionEventKind(std::string_view name) {
  for (MissionEventKind kind : {MissionEventKind::kDispatched, MissionEventKind::kPauseRequested,
                                MissionEventKind::kResumeRequested, MissionEventKind::kPaused,
                                MissionEventKind::kResumed, MissionEventKind::kResumedAfterRestart,
                                MissionEventKind::kLinkLost, MissionEventKind::kLinkRestored}) {
    if (name == MissionEventKindName(kind)) return kind;
  }
  return std::nullopt;
}

bool IsActive(MissionStatus status) {
  return status == MissionStatus::kDispatched || status == MissionStatus::kAccepted ||
         status == MissionStatus::kRunning;
}

bool IsEnded(MissionStatus status) {
  return status == MissionStatus::kCompleted || status == MissionStatus::kAborted ||
         status == MissionStatus::kCancelled;
}

bool IsAllowedTransition(MissionStatus from, MissionStatus to) {
  if (from == to) return true;
  switch (to) {
    case MissionStatus::kPlanned:
      return false;  // nothing goes back to planned
    case MissionStatus::kDispatched:
      return from == MissionStatus::kPlanned || from == MissionStatus::kAborted ||
             from == MissionStatus::kCancelled;
    case MissionStatus::kAccepted:
      return from == MissionStatus::kDispatched;
    case MissionStatus::kRunning:
      return from == MissionStatus::kAccepted;
    case MissionStatus::kCompleted:
      return from == MissionStatus::kRunning;
    case MissionStatus::kAborted:
      return IsActive(from);
    case MissionStatus::kCancelled:
      return from == MissionStatus::kPlanned || IsActive(from);
  }
  return false;
}

const char* RoleName(Role role) {
  switch (role) {
    case Role::kViewer:
      return "viewer";
    case Role::kOperator:
      return "operator";
    case Role::kAdmin:
      return "admin";
  }
  return "unknown";
}

std::optional<Role> ParseRole(std::string_view name) {
  for (Role role : kRoles) {
    if (name == RoleName(role)) return role;
  }
  return std::nullopt;
}

}  // namespace furrow::storage
