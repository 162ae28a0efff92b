// The report of a run: planned path against the tracked poses of the run's stored telemetry.
//
// Contract: ComputeRunReport reads the run's samples and summary from the Store and measures
// them against the mission (engine MetricsFromTrack); without a run (a mission never
// dispatched) it reports no samples. The body is the JSON served by the report routes
// (schema Report); covered_sample_count is the number of samples it was computed from, which
// Store::SetRunReport checks so that a report is kept only while it covers every sample.
// A resumed run's report measures its progress from its start_s_m, and its as-seeded map also
// covers the runs it resumes (their samples are not in covered_sample_count: they ended before
// it started).
// Errors: the Store's, and kInternal for a stored mission document that does not decode.
#pragma once

#include <cstdint>
#include <string>

#include "engine/status.h"
#include "storage/store.h"

namespace furrow::api {

struct RunReport {
  std::string json;
  int64_t covered_sample_count = 0;
};

// `run` is null for a mission without runs.
StatusOr<RunReport> ComputeRunReport(storage::Store& store, const storage::MissionRecord& mission,
                                     const storage::RunRecord* run);

}  // namespace furrow::api
