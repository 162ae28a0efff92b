#include "api/run_report.h"

#include <algorithm>
#include <climits>
#include <nlohmann/json.hpp>
#include <vector>

#include "api/codec.h"
#include "engine/body_clearance.h"
#include "engine/field.h"
#include "engine/metrics.h"
#include "routes.h"

namespace furrow::api {

using nlohmann::json;

namespace {

// The pauses of a run, from its mission's lifecycle log: each from the robot's
// confirmation of a pause to that of the resume (open while it is still paused).
json PausesJson(const std::vector<storage::MissionEventRecord>& events) {
  json intervals = json::array();
  double paused_s = 0;
  std::optional<int64_t> paused_at;
  for (const storage::MissionEventRecord& e : events) {
    switch (e.kind) {
      case storage::MissionEventKind::kDispatched:
        intervals = json::array();
        paused_s = 0;
        paused_at.reset();
        break;
      case storage::MissionEventKind::kPaused:
        if (!paused_at) paused_at = e.at_unix_ms;
        break;
      case storage::MissionEventKind::kResumed:
        if (paused_at) {
          const double duration_s = (e.at_unix_ms - *paused_at) / 1000.0;
          intervals.push_back({{"paused_at", IsoTime(*paused_at)},
                               {"resumed_at", IsoTime(e.at_unix_ms)},
                               {"duration_s", duration_s}});
          paused_s += duration_s;
          paused_at.reset();
        }
        break;
      case storage::MissionEventKind::kResumedAfterRestart:
      case storage::MissionEventKind::kPauseRequested:
      case storage::MissionEventKind::kResumeRequested:
      case storage::MissionEventKind::kLinkLost:
      case storage::MissionEventKind::kLinkRestored:
        break;
    }
  }
  if (paused_at) {
    intervals.push_back(
        {{"paused_at", IsoTime(*paused_at)}, {"resumed_at", nullptr}, {"duration_s", nullptr}});
  }
  return {{"count", intervals.size()},
          {"time_paused_s", paused_s},
          {"paused_now", paused_at.has_value()},
          {"intervals", intervals}};
}

// The agent restarts the run went on after: when furrowd saw each and the arc length it went on
// from (null when the robot restarted more than once between two of its reports).
json RestartsJson(const std::vector<storage::MissionEventRecord>& events) {
  json restarts = json::array();
  for (const storage::MissionEventRecord& e : events) {
    if (e.kind == storage::MissionEventKind::kDispatched) restarts = json::array();
    if (e.kind != storage::MissionEventKind::kResumedAfterRestart) continue;
    restarts.push_back(
        {{"at", IsoTime(e.at_unix_ms)}, {"path_s_m", e.path_s_m ? json(*e.path_s_m) : json()}});
  }
  return {{"count", restarts.size()}, {"list", restarts}};
}

// The mission's lifecycle entries during `run`: from its dispatch to its end.
StatusOr<std::vector<storage::MissionEventRecord>> RunEvents(storage::Store& store,
                                                             const storage::RunRecord& run) {
  StatusOr<std::vector<storage::MissionEventRecord>> events =
      store.ListMissionEvents(run.mission_id);
  if (!events.ok()) return events.status();
  std::vector<storage::MissionEventRecord> during;
  for (storage::MissionEventRecord& e : *events) {
    const bool after_start = e.at_unix_ms >= run.created_unix_ms;
    const bool before_end = run.ended_unix_ms == 0 || e.at_unix_ms <= run.ended_unix_ms;
    if (after_start && before_end) during.push_back(std::move(e));
  }
  return during;
}

// How far along the path the run got, measured from where it started (a resumed run starts
// part-way): its start, the largest path position its stored samples confirm (null before any),
// and the share of the path from its start to the end that it covered.
json PathProgressJson(const Mission& planned, const storage::RunRecord* run,
                      std::optional<double> reached_s_m) {
  const double length_m = planned.path.empty() ? 0 : planned.path.back().s_m;
  const double start_s_m = run != nullptr ? run->start_s_m : 0;
  const double ahead_m = length_m - start_s_m;
  const double share =
      reached_s_m && ahead_m > 0 ? std::clamp((*reached_s_m - start_s_m) / ahead_m, 0.0, 1.0) : 0;
  return {{"path_length_m", length_m},
          {"start_s_m", start_s_m},
          {"reached_s_m", reached_s_m ? json(*reached_s_m) : json()},
          {"share_of_run", share}};
}

// The tracked body's closest approach to the walls of the field planned with the mission (null
// before the first sample, or for a document without its field).
json TrackedClearance(const json& document, const Mission& mission,
                      const std::vector<TrackedPose>& track) {
  const auto field_json = document.find("field");
  if (track.empty() || field_json == document.end()) return nullptr;
  const ApiResult<Field> field = FieldFromJson(*field_json);
  if (!field.ok()) return nullptr;
  const StatusOr<ValidField> valid = ValidateField(*field);
  if (!valid.ok()) return nullptr;
  return BodyClearanceToJson(MeasureBodyClearance(valid->free_space, mission.params.robot.Outline(),
                                                  BodyPosesOfTrack(track)));
}

}  // namespace

StatusOr<RunReport> ComputeRunReport(storage::Store& store, const storage::MissionRecord& mission,
                                     const storage::RunRecord* run) {
  const json document = json::parse(mission.document, nullptr, false);
  ApiResult<Mission> planned = MissionFromJson(document);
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
  std::optional<double> reached_s_m;  // the largest stored path position
  for (const storage::TelemetryRow& row : rows) {
    track.push_back(
        {row.t_s, Pose2D{row.x_m, row.y_m, row.heading_rad}, row.speed_mps, row.path_s_m});
    path_positions += row.path_s_m.has_value();
    if (row.path_s_m) reached_s_m = std::max(reached_s_m.value_or(*row.path_s_m), *row.path_s_m);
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
  std::vector<storage::MissionEventRecord> events;
  if (run != nullptr) {
    StatusOr<std::vector<storage::MissionEventRecord>> during = RunEvents(store, *run);
    if (!during.ok()) return during.status();
    events = std::move(*during);
  }
  out["pauses"] = PausesJson(events);
  out["restarts"] = RestartsJson(events);
  // Also given with the pauses, where it was first reported.
  out["pauses"]["resumed_after_restart"] = out["restarts"]["count"];
  out["path_progress"] = PathProgressJson(*planned, run, reached_s_m);
  out["resumed_from_run_id"] =
      run != nullptr && run->resumed_from_run_id > 0 ? json(run->resumed_from_run_id) : json();
  const int64_t covered_sample_count = static_cast<int64_t>(rows.size());
  StatusOr<json> as_seeded = AsSeededSummary(store, mission, *planned, run, std::move(rows));
  if (!as_seeded.ok()) return as_seeded.status();
  out["as_seeded"] = std::move(*as_seeded);
  out["clearance"] = TrackedClearance(document, *planned, track);
  return RunReport{out.dump(), covered_sample_count};
}

}  // namespace furrow::api
