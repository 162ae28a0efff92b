// The fleet routes: robots, dispatch and cancel of missions, and a mission's live event stream
// (Server-Sent Events), all over the Fleet interface (api/fleet.h).
#include <cmath>
#include <map>

#include "api/fleet.h"
#include "routes.h"

namespace furrow::api {
namespace {

using nlohmann::json;

HttpResponse NoFleet(const RoutedRequest& request) {
  return ProblemResponse(503, "this furrowd runs without a fleet link", request.http.target);
}

// The robot as served; `projection` is its mission's field's ("" for none or a native field),
// which puts lon and lat beside the local pose.
json RobotToJson(const RobotView& robot, std::string_view projection) {
  json out = {
      {"id", robot.id},
      {"status", robot.status},
      {"last_seen", robot.last_seen_unix_ms > 0 ? json(IsoTime(robot.last_seen_unix_ms)) : json()},
      {"mission_id", robot.mission_id > 0 ? json(robot.mission_id) : json()},
      {"mode", robot.mode},
      {"progress", robot.progress},
      {"pose", {{"x_m", robot.x_m}, {"y_m", robot.y_m}, {"heading_rad", robot.heading_rad}}},
      {"speed_mps", robot.speed_mps}};
  if (auto ll = RoundedLonLat(projection, robot.x_m, robot.y_m)) {
    out["pose"]["lon"] = ll->first;
    out["pose"]["lat"] = ll->second;
  }
  if (robot.certificate_not_after) {
    const std::string& not_after = *robot.certificate_not_after;
    out["certificate"] = {{"not_after", not_after.empty() ? json() : json(not_after)}};
  }
  return out;
}

// 202 with the mission's summary after a successful dispatch or cancel.
HttpResponse Accepted(const ServiceContext& context, int64_t mission_id,
                      const RoutedRequest& request) {
  StatusOr<storage::MissionRecord> record = context.store().GetMission(mission_id);
  if (!record.ok()) return StoreProblem(record.status(), request);
  HttpResponse response = JsonResponse(202, MissionEnvelope(*record).dump());
  response.SetHeader("Location", "/v1/missions/" + std::to_string(mission_id));
  return response;
}

HttpResponse Dispatch(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<int64_t> id = PathId(request, &problem);
  if (!id) return problem;
  std::optional<json> body = ReadJsonBody(request, {"application/json"}, &problem);
  if (!body) return problem;
  if (!body->is_object()) {
    return InvalidProblem({StatusCode::kInvalidArgument, "", "expected a JSON object"}, request);
  }
  auto robot_id = body->find("robot_id");
  if (robot_id == body->end()) {
    return InvalidProblem({StatusCode::kInvalidArgument, "/robot_id", "is required"}, request);
  }
  if (!robot_id->is_string() || robot_id->get_ref<const std::string&>().empty()) {
    return InvalidProblem({StatusCode::kInvalidArgument, "/robot_id", "must be a non-empty string"},
                          request);
  }
  for (const auto& [key, value] : body->items()) {
    if (key != "robot_id") {
      return InvalidProblem({StatusCode::kInvalidArgument, "/" + key, "is not a known member"},
                            request);
    }
  }
  if (!context.options.fleet) return NoFleet(request);
  Status status = context.options.fleet->Dispatch(*id, robot_id->get<std::string>());
  if (!status.ok()) return StoreProblem(status, request);
  return Accepted(context, *id, request);
}

// Cancel, pause and resume: a body-less POST on the mission, answered like a dispatch.
HttpResponse MissionCommand(const ServiceContext& context, const RoutedRequest& request,
                            Status (Fleet::*command)(int64_t)) {
  HttpResponse problem;
  std::optional<int64_t> id = PathId(request, &problem);
  if (!id) return problem;
  if (!context.options.fleet) return NoFleet(request);
  Status status = (context.options.fleet->*command)(*id);
  if (!status.ok()) return StoreProblem(status, request);
  return Accepted(context, *id, request);
}

// The optional body of POST /resume: {"from_s_m": X, "robot_id": R}, both optional.
std::optional<RunResume> ReadRunResume(const RoutedRequest& request, HttpResponse* problem) {
  RunResume resume;
  if (request.http.body.empty()) return resume;
  std::optional<json> body = ReadJsonBody(request, {"application/json"}, problem);
  if (!body) return std::nullopt;
  auto fail = [&](const std::string& pointer, const std::string& detail) {
    *problem = InvalidProblem({StatusCode::kInvalidArgument, pointer, detail}, request);
    return std::nullopt;
  };
  if (!body->is_object()) return fail("", "expected a JSON object");
  for (const auto& [key, value] : body->items()) {
    if (key == "from_s_m") {
      if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0) {
        return fail("/from_s_m", "must be a finite number of metres along the path, 0 or more");
      }
      resume.from_s_m = value.get<double>();
    } else if (key == "robot_id") {
      if (!value.is_string() || value.get_ref<const std::string&>().empty()) {
        return fail("/robot_id", "must be a non-empty string");
      }
      resume.robot_id = value.get<std::string>();
    } else {
      return fail("/" + key, "is not a known member (from_s_m, robot_id)");
    }
  }
  return resume;
}

// POST /resume. A mission whose latest run was aborted or cancelled, or a request with a body:
// a new run resumed from that one (202 with the mission's summary and the new run). Otherwise
// the paused run goes on (as MissionCommand).
HttpResponse Resume(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<int64_t> id = PathId(request, &problem);
  if (!id) return problem;
  std::optional<RunResume> resume = ReadRunResume(request, &problem);
  if (!resume) return problem;
  Fleet* fleet = context.options.fleet;
  if (!fleet) return NoFleet(request);
  StatusOr<storage::MissionRecord> record = context.store().GetMission(*id);
  if (!record.ok()) return StoreProblem(record.status(), request);
  const bool ended_early = record->status == storage::MissionStatus::kAborted ||
                           record->status == storage::MissionStatus::kCancelled;
  if (!ended_early && !resume->from_s_m && resume->robot_id.empty()) {
    return MissionCommand(context, request, &Fleet::Resume);
  }
  StatusOr<int64_t> run_id = fleet->ResumeRun(*id, *resume);
  if (!run_id.ok()) {
    const ErrorLocation* where = run_id.status().location();
    if (run_id.status().code() == StatusCode::kInvalidArgument && where != nullptr) {
      return InvalidProblem({StatusCode::kInvalidArgument, "/" + where->name, where->detail},
                            request);
    }
    return StoreProblem(run_id.status(), request);
  }
  record = context.store().GetMission(*id);
  if (!record.ok()) return StoreProblem(record.status(), request);
  StatusOr<storage::RunRecord> run = context.store().GetRun(*run_id);
  if (!run.ok()) return StoreProblem(run.status(), request);
  json body = MissionEnvelope(*record);
  body["run"] = RunToJson(*run);
  HttpResponse response = JsonResponse(202, body.dump());
  response.SetHeader("Location",
                     "/v1/missions/" + std::to_string(*id) + "/runs/" + std::to_string(*run_id));
  return response;
}

// The projection of the robot's mission's field; "" without a mission or when it is gone (a
// pose without lon/lat is still a pose).
std::string RobotProjection(const ServiceContext& context, const RobotView& robot) {
  if (robot.mission_id <= 0) return "";
  StatusOr<std::string> projection = MissionProjection(context, robot.mission_id);
  return projection.ok() ? *projection : "";
}

HttpResponse ListRobots(const ServiceContext& context, const RoutedRequest& request) {
  if (!context.options.fleet) return NoFleet(request);
  json robots = json::array();
  std::map<int64_t, std::string> projections;  // by mission: robots often share a few
  for (const RobotView& robot : context.options.fleet->ListRobots()) {
    auto known = projections.find(robot.mission_id);
    if (known == projections.end()) {
      known = projections.emplace(robot.mission_id, RobotProjection(context, robot)).first;
    }
    robots.push_back(RobotToJson(robot, known->second));
  }
  return JsonResponse(200, json{{"robots", robots}}.dump());
}

HttpResponse GetRobot(const ServiceContext& context, const RoutedRequest& request) {
  if (!context.options.fleet) return NoFleet(request);
  StatusOr<RobotView> robot = context.options.fleet->GetRobot(request.path_params.at("id"));
  if (!robot.ok()) return StoreProblem(robot.status(), request);
  return JsonResponse(200, RobotToJson(*robot, RobotProjection(context, *robot)).dump());
}

// One SSE frame. data_json is a single-line JSON dump, so one data line suffices.
std::string EventFrame(const FleetEvent& event) {
  return "event: " + event.event + "\ndata: " + event.data_json + "\n\n";
}

HttpResponse Events(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<int64_t> id = PathId(request, &problem);
  if (!id) return problem;
  std::optional<int64_t> hz = QueryInteger(request, "hz", 1, 50, 5, &problem);
  if (!hz) return problem;
  if (StatusOr<storage::MissionRecord> record = context.store().GetMission(*id); !record.ok()) {
    return StoreProblem(record.status(), request);
  }
  Fleet* fleet = context.options.fleet;
  if (!fleet) return NoFleet(request);
  HttpResponse response;
  response.SetHeader("Content-Type", "text/event-stream");
  response.SetHeader("Cache-Control", "no-cache");
  // Reverse proxies (nginx) would otherwise buffer the stream.
  response.SetHeader("X-Accel-Buffering", "no");
  response.start_stream = [fleet, mission_id = *id,
                           hz = static_cast<double>(*hz)](std::shared_ptr<ResponseStream> stream) {
    // A weak reference: the stream holds the subscription, which must not keep the stream.
    std::weak_ptr<ResponseStream> weak = stream;
    std::unique_ptr<Fleet::Subscription> subscription =
        fleet->Subscribe(mission_id, hz, [weak](const FleetEvent& event) {
          std::shared_ptr<ResponseStream> live = weak.lock();
          if (!live) return;
          live->Write(EventFrame(event));
          if (event.last) live->Close();
        });
    stream->Hold(std::shared_ptr<Fleet::Subscription>(std::move(subscription)));
  };
  return response;
}

}  // namespace

void AddFleetRoutes(const ServiceContext& context, std::vector<Route>* routes) {
  using storage::Role;
  routes->push_back({"POST",
                     "/v1/missions/{id}/dispatch",
                     Role::kOperator,
                     "Send a planned (or aborted, cancelled) mission to an idle online robot",
                     {202, 400, 401, 403, 404, 409, 415, 422, 503},
                     "DispatchRequest",
                     "MissionSummary",
                     {},
                     [context](const RoutedRequest& r) { return Dispatch(context, r); }});
  routes->push_back(
      {"POST",
       "/v1/missions/{id}/cancel",
       Role::kOperator,
       "Cancel a planned mission, or ask its robot to stop an active one",
       {202, 401, 403, 404, 409, 503},
       "",
       "MissionSummary",
       {},
       [context](const RoutedRequest& r) { return MissionCommand(context, r, &Fleet::Cancel); }});
  routes->push_back(
      {"POST",
       "/v1/missions/{id}/pause",
       Role::kOperator,
       "Ask the robot of an active mission to pause (kept across link loss and "
       "restarts; idempotent)",
       {202, 401, 403, 404, 409, 503},
       "",
       "MissionSummary",
       {},
       [context](const RoutedRequest& r) { return MissionCommand(context, r, &Fleet::Pause); }});
  routes->push_back({"POST",
                     "/v1/missions/{id}/resume",
                     Role::kOperator,
                     "Ask the robot of a paused mission to go on (idempotent); or resume an "
                     "aborted or cancelled latest run as a new run from its last confirmed "
                     "position (or from_s_m) on the same robot",
                     {202, 400, 401, 403, 404, 409, 415, 422, 503},
                     "ResumeRequest",
                     "ResumeAnswer",
                     {},
                     [context](const RoutedRequest& r) { return Resume(context, r); }});
  routes->push_back({"GET",
                     "/v1/missions/{id}/events",
                     Role::kViewer,
                     "Server-Sent Events: the mission's status changes and downsampled "
                     "telemetry, until it ends",
                     {200, 400, 401, 403, 404, 503},
                     "",
                     "",
                     {"hz"},
                     [context](const RoutedRequest& r) { return Events(context, r); },
                     nullptr,
                     {{"text/event-stream", "",
                       "events \"status\", \"telemetry\" and \"lifecycle\" (pause, resume), "
                       "each a JSON object in data:"}}});
  routes->push_back({"GET",
                     "/v1/robots",
                     Role::kViewer,
                     "Every robot furrowd has seen, with status, pose and current mission",
                     {200, 401, 403, 503},
                     "",
                     "RobotList",
                     {},
                     [context](const RoutedRequest& r) { return ListRobots(context, r); }});
  routes->push_back({"GET",
                     "/v1/robots/{id}",
                     Role::kViewer,
                     "One robot",
                     {200, 401, 403, 404, 503},
                     "",
                     "Robot",
                     {},
                     [context](const RoutedRequest& r) { return GetRobot(context, r); }});
}

}  // namespace furrow::api
