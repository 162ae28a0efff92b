// Shared by the server tests that store telemetry behind furrowd's back: a run of the mission,
// walked through its lifecycle to its end, holding the given samples.
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include "storage/store.h"

namespace furrow::testing {

// Dispatches `mission_id` to `robot_id` as a new run, moves the run to `end` and stores `rows`
// under it (their run_id is set). Returns the run's id, 0 on failure (also a test failure).
inline int64_t StoreEndedRun(storage::Store& store, int64_t mission_id,
                             std::vector<storage::TelemetryRow> rows,
                             storage::MissionStatus end = storage::MissionStatus::kCompleted,
                             const std::string& robot_id = "r-stored") {
  StatusOr<storage::RunRecord> run = store.CreateRun(mission_id, storage::RunStart{robot_id});
  EXPECT_TRUE(run.ok()) << run.status().ToString();
  if (!run.ok()) return 0;
  std::vector<storage::MissionStatus> steps = {storage::MissionStatus::kAccepted,
                                               storage::MissionStatus::kRunning};
  if (end != storage::MissionStatus::kCompleted) steps.clear();
  steps.push_back(end);
  for (storage::MissionStatus to : steps) {
    StatusOr<storage::RunRecord> moved = store.UpdateRunStatus(run->id, to);
    EXPECT_TRUE(moved.ok()) << moved.status().ToString();
  }
  for (storage::TelemetryRow& row : rows) row.run_id = run->id;
  store.telemetry_writer().Enqueue(std::move(rows));
  EXPECT_TRUE(store.telemetry_writer().Flush().ok());
  return run->id;
}

}  // namespace furrow::testing
