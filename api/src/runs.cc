// The /v1/missions/{id}/runs routes: a mission's runs (each dispatch is one), and the run a
// telemetry or report request is about.
#include <nlohmann/json.hpp>

#include "routes.h"

namespace furrow::api {
namespace {

using nlohmann::json;

json OptionalTime(int64_t unix_ms) {
  return unix_ms > 0 ? json(IsoTime(unix_ms)) : json();
}

// The kept report's lateral RMS, null while the run has none.
json KeptLateralRms(const storage::RunRecord& run) {
  if (run.report_json.empty()) return json();
  const json report = json::parse(run.report_json, nullptr, false);
  const json::json_pointer rms("/metrics/lateral_m/rms");
  return report.is_object() && report.contains(rms) ? report.at(rms) : json();
}

HttpResponse ListRuns(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<int64_t> id = PathId(request, &problem);
  if (!id) return problem;
  StatusOr<std::vector<storage::RunRecord>> runs = context.store().ListRuns(*id);
  if (!runs.ok()) return StoreProblem(runs.status(), request);
  json items = json::array();
  for (const storage::RunRecord& run : *runs) items.push_back(RunToJson(run));
  return JsonResponse(200, json{{"mission_id", *id}, {"runs", items}}.dump());
}

HttpResponse GetRun(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<RunSelection> selected = SelectRun(context, request, &problem);
  if (!selected) return problem;
  return JsonResponse(200, RunToJson(*selected->run).dump());
}

}  // namespace

json RunToJson(const storage::RunRecord& run) {
  return {
      {"id", run.id},
      {"mission_id", run.mission_id},
      {"status", storage::MissionStatusName(run.status)},
      {"robot_id", run.robot_id.empty() ? json() : json(run.robot_id)},
      {"created_at", IsoTime(run.created_unix_ms)},
      {"started_at", OptionalTime(run.started_unix_ms)},
      {"ended_at", OptionalTime(run.ended_unix_ms)},
      {"start_s_m", run.start_s_m},
      {"sample_count", run.sample_count},
      {"resumed_from_run_id", run.resumed_from_run_id > 0 ? json(run.resumed_from_run_id) : json()},
      {"lateral_rms_m", KeptLateralRms(run)},
      {"confirmed_s_m", run.confirmed_s_m ? json(*run.confirmed_s_m) : json()}};
}

std::optional<RunSelection> SelectRun(const ServiceContext& context, const RoutedRequest& request,
                                      HttpResponse* problem) {
  std::optional<int64_t> id = PathId(request, problem);
  if (!id) return std::nullopt;
  StatusOr<storage::MissionRecord> mission = context.store().GetMission(*id);
  if (!mission.ok()) {
    *problem = StoreProblem(mission.status(), request);
    return std::nullopt;
  }
  RunSelection selection{std::move(*mission), std::nullopt};
  int64_t run_id = selection.mission.current_run_id;
  if (request.path_params.count("run") > 0) {
    std::optional<int64_t> parsed = PathId(request, problem, "run");
    if (!parsed) return std::nullopt;
    run_id = *parsed;
  } else if (run_id == 0) {
    return selection;  // never dispatched: no run
  }
  StatusOr<storage::RunRecord> run = context.store().GetRun(run_id);
  if (run.ok() && run->mission_id != selection.mission.id) {
    run = Status::NotFound("run " + std::to_string(run_id) + " is not a run of mission " +
                           std::to_string(selection.mission.id));
  }
  if (!run.ok()) {
    *problem = StoreProblem(run.status(), request);
    return std::nullopt;
  }
  selection.run = std::move(*run);
  return selection;
}

void AddRunRoutes(const ServiceContext& context, std::vector<Route>* routes) {
  using storage::Role;
  routes->push_back({"GET",
                     "/v1/missions/{id}/runs",
                     Role::kViewer,
                     "The mission's runs (one per dispatch), oldest first",
                     {200, 401, 403, 404, 429},
                     "",
                     "RunList",
                     {},
                     [context](const RoutedRequest& r) { return ListRuns(context, r); }});
  routes->push_back({"GET",
                     "/v1/missions/{id}/runs/{run}",
                     Role::kViewer,
                     "One run of the mission",
                     {200, 401, 403, 404, 429},
                     "",
                     "Run",
                     {},
                     [context](const RoutedRequest& r) { return GetRun(context, r); }});
}

}  // namespace furrow::api
