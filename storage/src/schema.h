// The schema and its numbered migrations, tracked by PRAGMA user_version.
//
// Contract: migration N takes a file at user_version N-1 to N in one BEGIN IMMEDIATE
// transaction (so a crash or a second process never sees half of it); a file above
// kSchemaVersion was written by a newer Furrow and is refused with kFailedPrecondition.
#pragma once

#include "engine/status.h"
#include "sqlite.h"

namespace furrow::storage {

// The newest schema version this build knows.
inline constexpr int kSchemaVersion = 9;

// Migrates the file to `target_version` (at most kSchemaVersion; tests stop early to build old
// files) and returns the version it is at afterwards.
StatusOr<int> Migrate(Connection& connection, int target_version = kSchemaVersion);

}  // namespace furrow::storage
