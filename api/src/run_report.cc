#include "api/run_report.h"

#include <climits>
#include <nlohmann/json.hpp>
#include <vector>

#include "api/codec.h"
#include "routes.h"
#include "engine/metrics.h"

namespace furrow::api {

using nlohmann::json;

StatusOr<RunReport> ComputeRunReport(storage::Store& store, const storage::MissionRecord& mission,
                                     const storage::RunRecord* run) {
  ApiResult<Mission> planned = MissionFromJson(json::parse(mission.document, nullptr, false));
  if (!planned.ok()) {
    return Status::Internal("stored mission " + std::to_string(mission.id) +
                            " is invalid: " + planned.error().detail);
  }
  std::vector<storage::TelemetryRow> rows;
  storage::TelemetrySummary summary;
  if (run != nullptr) {
    storage::TelemetryQuery all;
    all.limit = INT_MAX;
    StatusOr<std::vector<storage::TelemetryRow>> read = store.ReadTelemetry(run->id, all);
    if (!read.ok()) return read.status();
    rows = std::move(*read);
    StatusOr<storage::TelemetrySummary> summarized = store.SummarizeTelemetry(run->id);
    if (!summarized.ok()) return summarized.status();
    summary = *summarized;
  }
  std::vector<TrackedPose> track;
  track.reserve(rows.size());
  int64_t path_positions = 0;
  for (const storage::TelemetryRow& row : rows) {
    track.push_back(
        {row.t_s, Pose2D{row.x_m, row.y_m, row.heading_rad}, row.speed_mps, row.path_s_m});
    path_positions += row.path_s_m.has_value();
  }
  const storage::MissionStatus status = run != nullptr ? run->status : mission.status;
  json out = {{"mission_id", mission.id},
              {"run_id", run != nullptr ? json(run->id) : json()},
              {"status", storage::MissionStatusName(status)},
              {"sample_count", summary.count},
              {"path_position_count", path_positions},
              {"seq",
               {{"min", summary.min_seq},
                {"max", summary.max_seq},
                {"contiguous", summary.contiguous_seq},
                {"missing", summary.missing}}},
              {"metrics", RunMetricsToJson(MetricsFromTrack(*planned, track))}};
  StatusOr<json> as_seeded = AsSeededSummary(store, mission, *planned, rows);
  if (!as_seeded.ok()) return as_seeded.status();
  out["as_seeded"] = std::move(*as_seeded);
  return RunReport{out.dump(), static_cast<int64_t>(rows.size())};
}

}  // namespace furrow::api
