// The /v1/missions routes: plan and store, list, read (JSON, GeoJSON, CSV), ISOXML export,
// telemetry, report.
#include <climits>
#include <cstdio>
#include <sstream>

#include "api/codec.h"
#include "api/downsample.h"
#include "api/geojson.h"
#include "api/isoxml_export.h"
#include "engine/metrics.h"
#include "engine/planner.h"
#include "routes.h"

namespace furrow::api {
namespace {

using nlohmann::json;

constexpr char kJson[] = "application/json";
constexpr char kGeoJson[] = "application/geo+json";
constexpr char kCsv[] = "text/csv";
constexpr char kZip[] = "application/zip";
constexpr char kXml[] = "application/xml";

// The envelope's members followed by the planner document's, without re-parsing the (large)
// document: both are JSON objects, so "{a}" + "{b}" becomes "{a,b}".
std::string MissionBody(const storage::MissionRecord& record) {
  std::string body = MissionEnvelope(record).dump();
  body.pop_back();
  if (record.document.size() > 2) body += ',';
  body.append(record.document, 1, std::string::npos);
  return body;
}

HttpResponse MissionJsonResponse(int status, const storage::MissionRecord& record) {
  HttpResponse response = JsonResponse(status, MissionBody(record));
  SetETag(&response, record.etag);
  if (status == 201) {
    response.SetHeader("Location", "/v1/missions/" + std::to_string(record.id));
  }
  return response;
}

// The answer to a request whose client went away (the server does not send it; it is logged).
HttpResponse CancelledProblem(const RoutedRequest& request) {
  return ProblemResponse(499, "the client went away: the work stopped and nothing was stored",
                         request.http.target);
}

// Validates the planning request and plans it; nullopt with *problem on failure.
std::optional<storage::MissionRecord> PlanRequestedMission(const ServiceContext& context,
                                                           const RoutedRequest& request,
                                                           HttpResponse* problem) {
  auto fail = [&](HttpResponse response) {
    *problem = std::move(response);
    return std::nullopt;
  };
  std::optional<json> body = ReadJsonBody(request, {kJson}, problem);
  if (!body) return std::nullopt;
  if (!body->is_object()) {
    return fail(
        InvalidProblem({StatusCode::kInvalidArgument, "", "expected a JSON object"}, request));
  }
  auto field_id = body->find("field_id");
  if (field_id == body->end()) {
    return fail(
        InvalidProblem({StatusCode::kInvalidArgument, "/field_id", "is required"}, request));
  }
  if (!field_id->is_number_integer() || field_id->get<int64_t>() <= 0) {
    return fail(InvalidProblem(
        {StatusCode::kInvalidArgument, "/field_id", "must be a positive integer field id"},
        request));
  }
  const int64_t field_id_value = field_id->get<int64_t>();
  json params_json = *body;
  params_json.erase("field_id");
  ApiResult<PlanParams> params = PlanParamsFromJson(params_json);
  if (!params.ok()) return fail(InvalidProblem(params.error(), request));

  StatusOr<storage::FieldRecord> field_record = context.store().GetField(field_id_value);
  if (!field_record.ok()) {
    if (field_record.status().code() == StatusCode::kNotFound) {
      return fail(ProblemResponse(422,
                                  "field " + std::to_string(field_id_value) + " does not exist",
                                  request.http.target, "/field_id"));
    }
    return fail(StoreProblem(field_record.status(), request));
  }
  ApiResult<Field> field = FieldFromJson(json::parse(field_record->field_json));
  if (!field.ok())
    return fail(ProblemResponse(500, "stored field is invalid", request.http.target));
  PlanLimits limits;
  limits.cancelled = [&request] { return request.http.Cancelled(); };
  StatusOr<Mission> mission = Plan(*field, *params, limits);
  if (!mission.ok()) {
    if (mission.status().code() == StatusCode::kCancelled) return fail(CancelledProblem(request));
    // A planner failure that names a parameter or a part of the field points at it.
    const ErrorLocation* where = mission.status().location();
    return fail(ProblemResponse(422, "the field cannot be planned: " + mission.status().message(),
                                request.http.target, where ? LocationPointer(*where) : ""));
  }
  MissionJsonOptions options;
  options.field = &*field;
  storage::MissionRecord record;
  record.field_id = field_id_value;
  record.request_json = body->dump();
  record.document = MissionToJson(*mission, options).dump();
  // The client that left while the document was encoded gets nothing stored either.
  if (request.http.Cancelled()) return fail(CancelledProblem(request));
  return record;
}

HttpResponse CreateMission(const ServiceContext& context, const RoutedRequest& request) {
  auto create = [&](const storage::IdempotencyClaim* claim,
                    HttpResponse* problem) -> std::optional<storage::InsertOutcome> {
    std::optional<storage::MissionRecord> record = PlanRequestedMission(context, request, problem);
    if (!record) return std::nullopt;
    StatusOr<storage::InsertOutcome> outcome =
        context.store().InsertMission(std::move(*record), claim);
    if (!outcome.ok()) {
      *problem = StoreProblem(outcome.status(), request);
      return std::nullopt;
    }
    return *outcome;
  };
  auto respond = [&](int64_t id) {
    StatusOr<storage::MissionRecord> stored = context.store().GetMission(id);
    if (!stored.ok()) return StoreProblem(stored.status(), request);
    return MissionJsonResponse(201, *stored);
  };
  return IdempotentCreate(context, request, create, respond);
}

HttpResponse ListMissions(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<storage::ListQuery> page = ReadPage(context, request, &problem);
  if (!page) return problem;
  storage::MissionFilter filter;
  if (request.query.count("field_id")) {
    std::optional<int64_t> field_id = QueryInteger(request, "field_id", 1, INT64_MAX, 0, &problem);
    if (!field_id) return problem;
    filter.field_id = *field_id;
  }
  if (auto status = request.query.find("status"); status != request.query.end()) {
    filter.status = storage::ParseMissionStatus(status->second);
    if (!filter.status) {
      return ProblemResponse(400,
                             "status must be one of planned, dispatched, accepted, running, "
                             "completed, aborted, cancelled; not \"" +
                                 status->second + "\"",
                             request.http.target);
    }
  }
  StatusOr<std::vector<storage::MissionRecord>> missions =
      context.store().ListMissions(filter, *page);
  if (!missions.ok()) return StoreProblem(missions.status(), request);
  json items = json::array();
  for (const storage::MissionRecord& record : *missions) items.push_back(MissionEnvelope(record));
  const std::string next =
      NextPageToken(missions->empty() ? 0 : missions->back().id, missions->size(), page->limit);
  json out = {{"missions", items}, {"next_page_token", next.empty() ? json() : json(next)}};
  return JsonResponse(200, out.dump());
}

// Reads the {id} mission; on failure returns nullopt with the problem.
std::optional<storage::MissionRecord> ReadMission(const ServiceContext& context,
                                                  const RoutedRequest& request,
                                                  HttpResponse* problem) {
  std::optional<int64_t> id = PathId(request, problem);
  if (!id) return std::nullopt;
  StatusOr<storage::MissionRecord> record = context.store().GetMission(*id);
  if (!record.ok()) {
    *problem = StoreProblem(record.status(), request);
    return std::nullopt;
  }
  return std::move(record).value();
}

// The representations of a mission, the stored JSON first (the default).
const std::vector<std::string>& MissionMedia() {
  static const std::vector<std::string> media = {kJson, kGeoJson, kCsv};
  return media;
}

// A mission read renders GeoJSON or CSV from the document (heavy), or answers the stored JSON
// document as it is (light: a copy, no computation).
bool RendersMission(const HttpRequest& request) {
  const std::optional<std::string> media = Negotiate(request, MissionMedia());
  return media && *media != kJson;
}

HttpResponse GetMission(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<std::string> media = Negotiate(request.http, MissionMedia());
  if (!media) {
    return ProblemResponse(406,
                           "missions are served as application/json, application/geo+json "
                           "or text/csv",
                           request.http.target);
  }
  std::optional<storage::MissionRecord> record = ReadMission(context, request, &problem);
  if (!record) return problem;
  if (*media == kJson) {
    if (auto not_modified = NotModified(request, record->etag)) return *not_modified;
    return MissionJsonResponse(200, *record);
  }
  // Each representation has its own ETag: a cache must not answer one with another.
  const std::string etag = record->etag + (*media == kCsv ? "-csv" : "-geo");
  if (auto not_modified = NotModified(request, etag)) return *not_modified;
  StatusOr<storage::FieldRecord> field = context.store().GetField(record->field_id);
  if (!field.ok()) return StoreProblem(field.status(), request);
  const json document = json::parse(record->document);
  HttpResponse response;
  if (*media == kCsv) {
    std::string csv = MissionPathCsv(document, field->projection);
    if (csv.empty()) return ProblemResponse(500, "stored mission has no path", request.http.target);
    response = JsonResponse(200, std::move(csv), "text/csv; charset=utf-8");
  } else {
    ApiResult<json> geojson = MissionToGeoJson(document, field->projection);
    if (!geojson.ok()) return ProblemResponse(500, geojson.error().detail, request.http.target);
    response = JsonResponse(200, geojson->dump(), kGeoJson);
  }
  SetETag(&response, etag);
  return response;
}

// ISOXML TASKDATA of a mission on a geo-referenced field: a zip of TASKDATA/TASKDATA.XML (the
// default, what a terminal loads from a USB stick), or the bare TASKDATA.XML.
HttpResponse GetMissionTaskData(const ServiceContext& context, const RoutedRequest& request) {
  static const std::vector<std::string> media = {kZip, kXml};
  std::optional<std::string> chosen = Negotiate(request.http, media);
  if (!chosen) {
    return ProblemResponse(406, "ISOXML TASKDATA is served as application/zip or application/xml",
                           request.http.target);
  }
  HttpResponse problem;
  std::optional<storage::MissionRecord> record = ReadMission(context, request, &problem);
  if (!record) return problem;
  const std::string etag = record->etag + (*chosen == kZip ? "-isoxml-zip" : "-isoxml-xml");
  if (auto not_modified = NotModified(request, etag)) return *not_modified;
  StatusOr<storage::FieldRecord> field = context.store().GetField(record->field_id);
  if (!field.ok()) return StoreProblem(field.status(), request);
  if (field->projection.empty()) {
    return ProblemResponse(409,
                           "mission " + std::to_string(record->id) + " is on field " +
                               std::to_string(field->id) +
                               ", posted in local metres without a geo-reference, and ISOXML "
                               "positions are WGS 84 latitude and longitude: post the field as "
                               "a GeoJSON Feature (longitude, latitude) and plan on it",
                           request.http.target);
  }
  ApiResult<std::string> xml = MissionTaskDataXml(json::parse(record->document), field->projection);
  if (!xml.ok()) return ProblemResponse(500, xml.error().detail, request.http.target);
  const std::string name = "mission-" + std::to_string(record->id) + "-taskdata";
  HttpResponse response;
  if (*chosen == kZip) {
    ApiResult<std::string> zip = TaskDataZip(*xml, record->created_unix_ms / 1000);
    if (!zip.ok()) return ProblemResponse(500, zip.error().detail, request.http.target);
    response = JsonResponse(200, std::move(*zip), kZip);
    response.SetHeader("Content-Disposition", "attachment; filename=\"" + name + ".zip\"");
  } else {
    response = JsonResponse(200, std::move(*xml), "application/xml; charset=utf-8");
  }
  SetETag(&response, etag);
  return response;
}

json TelemetryRowToJson(const storage::TelemetryRow& row) {
  return {{"seq", row.seq},
          {"t_s", row.t_s},
          {"x_m", row.x_m},
          {"y_m", row.y_m},
          {"heading_rad", row.heading_rad},
          {"speed_mps", row.speed_mps},
          {"lateral_error_m", row.lateral_error_m},
          {"heading_error_rad", row.heading_error_rad},
          {"segment", row.segment},
          {"path_s_m", row.path_s_m ? json(*row.path_s_m) : json()}};
}

// The telemetry as CSV; with a projection (a geo-referenced field) each row also has the
// position's lon and lat, like the mission's path CSV.
std::string TelemetryCsv(const std::vector<storage::TelemetryRow>& rows,
                         std::string_view projection) {
  std::ostringstream out;
  out.precision(10);
  out << "seq,t_s,x_m,y_m,heading_rad,speed_mps,lateral_error_m,heading_error_rad,segment,path_s_m"
      << (projection.empty() ? "\n" : ",lon,lat\n");
  char lon_lat[64];
  for (const storage::TelemetryRow& row : rows) {
    out << row.seq << ',' << row.t_s << ',' << row.x_m << ',' << row.y_m << ',' << row.heading_rad
        << ',' << row.speed_mps << ',' << row.lateral_error_m << ',' << row.heading_error_rad << ','
        << row.segment << ',';
    if (row.path_s_m) out << *row.path_s_m;  // empty in rows stored before robots reported it
    if (!projection.empty()) {
      // A position that does not project (far outside the frame) leaves both cells empty.
      std::optional<std::pair<double, double>> ll = RoundedLonLat(projection, row.x_m, row.y_m);
      if (ll) {
        std::snprintf(lon_lat, sizeof lon_lat, ",%.*f,%.*f", kLonLatDecimals, ll->first,
                      kLonLatDecimals, ll->second);
      }
      out << (ll ? lon_lat : ",,");
    }
    out << '\n';
  }
  return out.str();
}

// The rows LTTB keeps of lateral error against time.
std::vector<storage::TelemetryRow> DownsampleLttb(std::vector<storage::TelemetryRow> rows,
                                                  std::size_t points) {
  if (rows.size() <= points) return rows;
  std::vector<double> t_s, lateral_m;
  t_s.reserve(rows.size());
  lateral_m.reserve(rows.size());
  for (const storage::TelemetryRow& row : rows) {
    t_s.push_back(row.t_s);
    lateral_m.push_back(row.lateral_error_m);
  }
  std::vector<storage::TelemetryRow> kept;
  kept.reserve(points);
  for (std::size_t i : LttbIndices(t_s, lateral_m, points)) kept.push_back(std::move(rows[i]));
  return kept;
}

HttpResponse GetTelemetry(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<std::string> media = Negotiate(request.http, {kJson, kCsv});
  if (!media) {
    return ProblemResponse(406, "telemetry is served as application/json or text/csv",
                           request.http.target);
  }
  storage::TelemetryQuery query;
  std::optional<int64_t> after = QueryInteger(request, "after_seq", -1, INT64_MAX, -1, &problem);
  if (!after) return problem;
  // Downsampling for charts: LTTB over the rows read, which are then all of them by default
  // (a chart wants the whole run in `points` samples).
  std::optional<int64_t> points;
  if (auto method = request.query.find("downsample"); method != request.query.end()) {
    if (method->second != "lttb") {
      return ProblemResponse(400, "downsample must be \"lttb\", not \"" + method->second + "\"",
                             request.http.target);
    }
    if (request.query.count("every")) {
      return ProblemResponse(400, "downsample and every cannot be combined", request.http.target);
    }
    points =
        QueryInteger(request, "points", 2, context.options.max_telemetry_limit, 1000, &problem);
    if (!points) return problem;
  } else if (request.query.count("points")) {
    return ProblemResponse(400, "points needs downsample=lttb", request.http.target);
  }
  std::optional<int64_t> limit =
      QueryInteger(request, "limit", 1, points ? INT_MAX : context.options.max_telemetry_limit,
                   points ? INT_MAX : 1000, &problem);
  if (!limit) return problem;
  std::optional<int64_t> every = QueryInteger(request, "every", 1, 1000000, 1, &problem);
  if (!every) return problem;
  query.after_seq = *after;
  query.limit = static_cast<int>(*limit);
  query.every = static_cast<int>(*every);

  std::optional<int64_t> id = PathId(request, &problem);
  if (!id) return problem;
  // An unknown mission is kNotFound from the read itself (checked in its transaction).
  StatusOr<std::vector<storage::TelemetryRow>> rows = context.store().ReadTelemetry(*id, query);
  if (!rows.ok()) return StoreProblem(rows.status(), request);
  const bool full = static_cast<int64_t>(rows->size()) == *limit;
  const std::optional<int64_t> next_after_seq =
      full ? std::optional<int64_t>(rows->back().seq) : std::nullopt;
  const std::size_t read_count = rows->size();
  if (points) *rows = DownsampleLttb(std::move(*rows), static_cast<std::size_t>(*points));
  if (*media == kCsv) {
    StatusOr<std::string> projection = MissionProjection(context, *id);
    if (!projection.ok()) return StoreProblem(projection.status(), request);
    return JsonResponse(200, TelemetryCsv(*rows, *projection), "text/csv; charset=utf-8");
  }
  json samples = json::array();
  for (const storage::TelemetryRow& row : *rows) samples.push_back(TelemetryRowToJson(row));
  json out = {{"mission_id", *id},
              {"samples", samples},
              {"next_after_seq", next_after_seq ? json(*next_after_seq) : json()}};
  if (points) out["downsampled_from"] = read_count;
  return JsonResponse(200, out.dump());
}

HttpResponse GetReport(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<storage::MissionRecord> record = ReadMission(context, request, &problem);
  if (!record) return problem;
  ApiResult<Mission> mission = MissionFromJson(json::parse(record->document));
  if (!mission.ok()) return ProblemResponse(500, "stored mission is invalid", request.http.target);
  storage::TelemetryQuery all;
  all.limit = INT_MAX;
  StatusOr<std::vector<storage::TelemetryRow>> rows =
      context.store().ReadTelemetry(record->id, all);
  if (!rows.ok()) return StoreProblem(rows.status(), request);
  StatusOr<storage::TelemetrySummary> summary = context.store().SummarizeTelemetry(record->id);
  if (!summary.ok()) return StoreProblem(summary.status(), request);
  std::vector<TrackedPose> track;
  track.reserve(rows->size());
  int64_t path_positions = 0;
  for (const storage::TelemetryRow& row : *rows) {
    track.push_back(
        {row.t_s, Pose2D{row.x_m, row.y_m, row.heading_rad}, row.speed_mps, row.path_s_m});
    path_positions += row.path_s_m.has_value();
  }
  json out = {{"mission_id", record->id},
              {"status", storage::MissionStatusName(record->status)},
              {"sample_count", summary->count},
              {"path_position_count", path_positions},
              {"seq",
               {{"min", summary->min_seq},
                {"max", summary->max_seq},
                {"contiguous", summary->contiguous_seq},
                {"missing", summary->missing}}},
              {"metrics", RunMetricsToJson(MetricsFromTrack(*mission, track))}};
  return JsonResponse(200, out.dump());
}

}  // namespace

json MissionEnvelope(const storage::MissionRecord& record) {
  return {{"id", record.id},
          {"field_id", record.field_id},
          {"status", storage::MissionStatusName(record.status)},
          {"robot_id", record.robot_id.empty() ? json() : json(record.robot_id)},
          {"created_at", IsoTime(record.created_unix_ms)},
          {"updated_at", IsoTime(record.updated_unix_ms)}};
}

void AddMissionRoutes(const ServiceContext& context, std::vector<Route>* routes) {
  using storage::Role;
  routes->push_back({"POST",
                     "/v1/missions",
                     Role::kOperator,
                     "Plan a coverage mission on a stored field and store it",
                     {201, 400, 401, 403, 413, 415, 422, 429, 503},
                     "MissionRequest",
                     "Mission",
                     {},
                     [context](const RoutedRequest& r) { return CreateMission(context, r); },
                     AlwaysHeavy});
  routes->push_back({"GET",
                     "/v1/missions",
                     Role::kViewer,
                     "List missions, oldest first",
                     {200, 400, 401, 403},
                     "",
                     "MissionList",
                     {"field_id", "status", "page_size", "page_token"},
                     [context](const RoutedRequest& r) { return ListMissions(context, r); }});
  routes->push_back({"GET",
                     "/v1/missions/{id}",
                     Role::kViewer,
                     "Read a mission: JSON, GeoJSON (Accept: application/geo+json) or the "
                     "sampled path as CSV (Accept: text/csv)",
                     {200, 304, 401, 403, 404, 406, 429, 503},
                     "",
                     "Mission",
                     {},
                     [context](const RoutedRequest& r) { return GetMission(context, r); },
                     RendersMission,
                     {{kGeoJson, "MissionFeatureCollection", ""},
                      {kCsv, "",
                       "the sampled path: header i,x_m,y_m,speed_mps,segment_type (and lon,lat "
                       "for a field posted as GeoJSON), one row per sample"}}});
  routes->push_back(
      {"GET",
       "/v1/missions/{id}/isoxml",
       Role::kViewer,
       "The mission as ISOXML TASKDATA for a tractor terminal: the field's "
       "boundary and obstacles and the rows as AB guidance lines, zipped as "
       "TASKDATA/TASKDATA.XML (or Accept: application/xml for the bare file)",
       {200, 304, 401, 403, 404, 406, 409, 429, 503},
       "",
       "",
       {},
       [context](const RoutedRequest& r) { return GetMissionTaskData(context, r); },
       AlwaysHeavy,
       {{"application/zip", "", "a zip holding TASKDATA/TASKDATA.XML (ISO 11783-10 version 4.3)"},
        {"application/xml", "", "the TASKDATA.XML file alone"}}});
  routes->push_back(
      {"GET",
       "/v1/missions/{id}/telemetry",
       Role::kViewer,
       "Stored telemetry samples in seq order (JSON or CSV); downsample=lttb&points=N "
       "keeps N samples that preserve the lateral error's shape",
       {200, 400, 401, 403, 404, 406, 429, 503},
       "",
       "Telemetry",
       {"after_seq", "limit", "every", "downsample", "points"},
       [context](const RoutedRequest& r) { return GetTelemetry(context, r); },
       AlwaysHeavy,
       {{kCsv, "",
         "header seq,t_s,x_m,y_m,heading_rad,speed_mps,lateral_error_m,heading_error_rad,"
         "segment, one row per sample"}}});
  routes->push_back({"GET",
                     "/v1/missions/{id}/report",
                     Role::kViewer,
                     "Planned vs tracked: lengths, run time, errors on straights and turns, "
                     "sample gaps",
                     {200, 401, 403, 404, 429, 503},
                     "",
                     "Report",
                     {},
                     [context](const RoutedRequest& r) { return GetReport(context, r); },
                     AlwaysHeavy});
}

}  // namespace furrow::api
