// The /v1/missions routes: plan and store, list, read (JSON, GeoJSON, CSV), ISOXML export,
// telemetry, report.
#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <memory>
#include <set>
#include <sstream>

#include "api/codec.h"
#include "api/downsample.h"
#include "api/geojson.h"
#include "api/isoxml_export.h"
#include "api/run_report.h"
#include "engine/metrics.h"
#include "engine/path.h"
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

// The name the planning request gave (checked when it was posted), or null.
json MissionName(const storage::MissionRecord& record) {
  const json request = json::parse(record.request_json, nullptr, /*allow_exceptions=*/false);
  auto name = request.is_object() ? request.find("name") : request.end();
  return name != request.end() && name->is_string() ? *name : json();
}

// The end of the JSON string that starts at text[i] (a quote): the index after its closing quote.
std::size_t StringEnd(std::string_view text, std::size_t i) {
  for (++i; i < text.size() && text[i] != '"'; ++i) {
    if (text[i] == '\\') ++i;
  }
  return std::min(i + 1, text.size());
}

// The end of the JSON value that starts at text[i]: only strings and nesting are tracked, so a
// path of a million samples is skipped over, not parsed.
std::size_t ValueEnd(std::string_view text, std::size_t i) {
  int depth = 0;
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      const std::size_t end = StringEnd(text, i);
      if (depth == 0) return end;
      i = end - 1;
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      if (depth == 0) return i;  // the end of the enclosing object: a scalar ended
      if (--depth == 0) return i + 1;
    } else if (c == ',' && depth == 0) {
      return i;
    }
  }
  return text.size();
}

// The members of the mission document a list shows (field_name, params, stats): each parsed
// alone, the heavy ones (path, segments, cells, field) skipped. The document is furrowd's own
// JSON object; anything unexpected ends the scan with the members found so far.
json ListedDocumentMembers(std::string_view document) {
  static const std::set<std::string, std::less<>> kListed = {"field_name", "params", "stats"};
  json members = json::object();
  const auto skip_space = [&](std::size_t i) {
    while (i < document.size() && std::isspace(static_cast<unsigned char>(document[i]))) ++i;
    return i;
  };
  std::size_t i = skip_space(0);
  if (i >= document.size() || document[i] != '{') return members;
  for (i = skip_space(i + 1); i < document.size() && document[i] == '"';) {
    const std::size_t key_end = StringEnd(document, i);
    const std::string_view key = document.substr(i + 1, key_end - i - 2);
    i = skip_space(key_end);
    if (i >= document.size() || document[i] != ':') break;
    const std::size_t value_start = skip_space(i + 1);
    const std::size_t value_end = ValueEnd(document, value_start);
    if (kListed.count(key) > 0) {
      json value = json::parse(document.substr(value_start, value_end - value_start), nullptr,
                               /*allow_exceptions=*/false);
      if (!value.is_discarded()) members[std::string(key)] = std::move(value);
    }
    i = skip_space(value_end);
    if (i >= document.size() || document[i] != ',') break;
    i = skip_space(i + 1);
  }
  return members;
}

// A mission in a list: its envelope and the document's listed members.
json MissionListItem(const storage::MissionRecord& record) {
  json item = ListedDocumentMembers(record.document);
  item.update(MissionEnvelope(record));
  return item;
}

// The envelope's members followed by the planner document's, without re-parsing the (large)
// document: both are JSON objects, so "{a}" + "{b}" becomes "{a,b}".
std::string MissionBody(const storage::MissionRecord& record, const std::string& document) {
  std::string body = MissionEnvelope(record).dump();
  body.pop_back();
  if (document.size() > 2) body += ',';
  body.append(document, 1, std::string::npos);
  return body;
}

// Whether a stored document may hold its path samples: missions stored before the path was kept
// as segments alone have `path` and `speeds_mps` (no other member of a mission document is
// named "path").
bool MayHoldPath(const std::string& document) {
  return document.find("\"path\":[") != std::string::npos;
}

// The mission JSON with every path sample, from a document stored without them: the envelope's
// and the document's members in json::dump's (sorted) order, `path` and `speeds_mps` rebuilt
// from the segments and written a window of a few thousand samples a piece, so that neither
// the text (tens of megabytes for a whole field) nor the samples (a hundred) are ever whole in
// memory. Byte for byte what MissionBody() gives for the document with its samples.
class MissionJsonWriter : public MissionTextWriter {
 public:
  MissionJsonWriter(std::string envelope, json document, Mission mission)
      : envelope_(std::move(envelope)),
        document_(std::move(document)),
        mission_(std::move(mission)),
        member_(document_.cbegin()) {}

  BodyStep Next(std::string* out) override {
    if (!started_) {
      started_ = true;
      envelope_.pop_back();  // its "}"
      *out += envelope_;
    }
    while (out->size() < kPieceBytes) {
      if (sampled_started_) {
        AppendSamples(out);
        continue;
      }
      const bool stored_left = member_ != document_.cend();
      const bool sampled_left = sampled_next_ < std::size(kSampledMembers);
      if (sampled_left && (!stored_left || kSampledMembers[sampled_next_] < member_.key())) {
        *out += ",\"";
        *out += kSampledMembers[sampled_next_];
        *out += "\":[";
        sampled_started_ = true;
      } else if (stored_left) {
        *out += ',';
        *out += json(member_.key()).dump();
        *out += ':';
        *out += member_.value().dump();
        ++member_;
      } else {
        *out += '}';
        return BodyStep::kDone;
      }
    }
    return BodyStep::kMore;
  }

 private:
  static constexpr std::size_t kPieceBytes = 64 * 1024;
  static constexpr std::size_t kSamplesPerPiece = 4096;
  static constexpr const char* kSampledMembers[] = {"path", "speeds_mps"};

  // The next samples of the member being written, and its end after the last. Each member
  // samples the path anew, a window at a time: the path is never whole in memory.
  void AppendSamples(std::string* out) {
    if (!samples_) {
      samples_ = std::make_unique<PathWindowSampler>(mission_.segments, mission_.params.robot,
                                                     mission_.params.sample_step_m);
    }
    const bool first_window = samples_->given() == 0;
    if (samples_->Next(kSamplesPerPiece, &window_)) {
      const json items = sampled_next_ == 0 ? PathPointsToJson(window_, 0, window_.size())
                                            : PathSpeedsToJson(window_, 0, window_.size());
      if (!first_window) *out += ',';
      const std::string text = items.dump();
      out->append(text, 1, text.size() - 2);  // without the array's brackets
      return;
    }
    *out += ']';
    samples_.reset();
    sampled_started_ = false;
    ++sampled_next_;
  }

  std::string envelope_;
  const json document_;
  const Mission mission_;        // its segments; the samples come from samples_
  json::const_iterator member_;  // the next stored member
  bool started_ = false;
  std::size_t sampled_next_ = 0;  // index into kSampledMembers
  bool sampled_started_ = false;
  std::unique_ptr<PathWindowSampler> samples_;  // of the member being written
  std::vector<PathSample> window_;
};

HttpResponse ProducedResponse(int status, std::shared_ptr<MissionTextWriter> writer,
                              std::string_view content_type) {
  HttpResponse response;
  response.status = status;
  response.SetHeader("Content-Type", std::string(content_type));
  response.body_producer = [writer = std::move(writer)](std::string& chunk) {
    return writer->Next(&chunk);
  };
  return response;
}

// The mission as JSON, its path samples included unless `with_path` is false.
HttpResponse MissionJsonResponse(int status, const storage::MissionRecord& record, bool with_path) {
  HttpResponse response;
  if (MayHoldPath(record.document)) {
    if (with_path) {
      response = JsonResponse(status, MissionBody(record, record.document));
    } else {
      json document = json::parse(record.document);
      document.erase("path");
      document.erase("speeds_mps");
      response = JsonResponse(status, MissionBody(record, document.dump()));
    }
  } else if (!with_path) {
    response = JsonResponse(status, MissionBody(record, record.document));
  } else {
    json document = json::parse(record.document);
    MissionDecodeOptions segments_only;  // the writer samples the path a window at a time
    segments_only.sample_path = false;
    ApiResult<Mission> mission = MissionFromJson(document, segments_only);
    if (mission.ok()) {
      response = ProducedResponse(
          status,
          std::make_shared<MissionJsonWriter>(MissionEnvelope(record).dump(), std::move(document),
                                              std::move(*mission)),
          kJson);
    } else {
      // No path to rebuild (a document without segments): served as stored, as reads always did.
      response = JsonResponse(status, MissionBody(record, record.document));
    }
  }
  if (status == 201) {
    response.SetHeader("Location", "/v1/missions/" + std::to_string(record.id));
  }
  return response;
}

// ?path=none leaves the samples out of a mission's JSON; ?path=full (the default) has them.
// nullopt with *problem for another value.
std::optional<bool> ReadPathQuery(const RoutedRequest& request, HttpResponse* problem) {
  auto path = request.query.find("path");
  if (path == request.query.end() || path->second == "full") return true;
  if (path->second == "none") return false;
  *problem = ProblemResponse(400, "path must be \"full\" or \"none\", not \"" + path->second + "\"",
                             request.http.target);
  return std::nullopt;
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
  if (auto name = body->find("name"); name != body->end()) {
    ApiResult<std::string> valid = NameFromJson(*name, "/name", kMissionNameRule);
    if (!valid.ok()) return fail(InvalidProblem(valid.error(), request));
  }
  json params_json = *body;
  params_json.erase("field_id");
  params_json.erase("name");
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
  // The path is stored as its segments alone: reads rebuild the samples (SamplePath is
  // deterministic), and the document of a whole field shrinks from tens of megabytes to one.
  MissionJsonOptions options;
  options.include_path = false;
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
    HttpResponse response = MissionJsonResponse(201, *stored, true);
    if (response.status == 201) SetETag(&response, stored->etag);
    return response;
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
  for (const storage::MissionRecord& record : *missions) items.push_back(MissionListItem(record));
  const std::string next =
      NextPageToken(missions->empty() ? 0 : missions->back().id, missions->size(), page->limit);
  json out = {{"missions", items}, {"next_page_token", next.empty() ? json() : json(next)}};
  return JsonResponse(200, out.dump());
}

// The representations of a mission, the stored JSON first (the default).
const std::vector<std::string>& MissionMedia() {
  static const std::vector<std::string> media = {kJson, kGeoJson, kCsv};
  return media;
}

// Whether the query has path=none (the header-time check; Handle() reads the query itself).
bool AsksNoPath(const HttpRequest& request) {
  const std::size_t query = request.target.find('?');
  if (query == std::string::npos) return false;
  for (std::size_t at = request.target.find("path=none", query); at != std::string::npos;
       at = request.target.find("path=none", at + 1)) {
    const char before = request.target[at - 1];
    const std::size_t after = at + std::strlen("path=none");
    if ((before == '?' || before == '&') &&
        (after == request.target.size() || request.target[after] == '&')) {
      return true;
    }
  }
  return false;
}

// A mission read renders GeoJSON or CSV from the document, or rebuilds the path samples of its
// JSON (heavy); the JSON without samples (?path=none) is the stored document as it is (light: a
// copy, no computation).
bool RendersMission(const HttpRequest& request) {
  const std::optional<std::string> media = Negotiate(request, MissionMedia());
  return media && (*media != kJson || !AsksNoPath(request));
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
  std::optional<bool> with_path = ReadPathQuery(request, &problem);
  if (!with_path) return problem;
  std::optional<storage::MissionRecord> record = ReadMission(context, request, &problem);
  if (!record) return problem;
  // Each representation has its own ETag: a cache must not answer one with another.
  std::string etag = record->etag;
  if (*media == kJson && !*with_path) etag += "-path-none";
  if (*media != kJson) etag += *media == kCsv ? "-csv" : "-geo";
  if (auto not_modified = NotModified(request, etag)) return *not_modified;
  HttpResponse response;
  if (*media == kJson) {
    response = MissionJsonResponse(200, *record, *with_path);
  } else {
    StatusOr<storage::FieldRecord> field = context.store().GetField(record->field_id);
    if (!field.ok()) return StoreProblem(field.status(), request);
    const json document = json::parse(record->document);
    // The text is written as it is made (chunked): the CSV of a whole field is hundreds of
    // megabytes.
    ApiResult<std::unique_ptr<MissionTextWriter>> writer =
        *media == kCsv ? NewMissionPathCsvWriter(document, field->projection)
                       : NewMissionGeoJsonWriter(document, field->projection);
    if (!writer.ok()) return ProblemResponse(500, writer.error().detail, request.http.target);
    response = ProducedResponse(200, std::move(*writer),
                                *media == kCsv ? "text/csv; charset=utf-8" : kGeoJson);
  }
  if (response.status == 200) SetETag(&response, etag);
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

// The telemetry as CSV, written TelemetryCsvWriter::kRowsPerPiece rows a piece; with a
// projection (a geo-referenced field) each row also has the position's lon and lat, like the
// mission's path CSV.
class TelemetryCsvWriter {
 public:
  static constexpr std::size_t kRowsPerPiece = 2048;

  TelemetryCsvWriter(std::vector<storage::TelemetryRow> rows, std::string projection)
      : rows_(std::move(rows)), projection_(std::move(projection)) {}

  BodyStep Next(std::string* piece) {
    std::ostringstream out;
    out.precision(10);
    if (next_ == 0) {
      out << "seq,t_s,x_m,y_m,heading_rad,speed_mps,lateral_error_m,heading_error_rad,segment,"
             "path_s_m"
          << (projection_.empty() ? "\n" : ",lon,lat\n");
    }
    char lon_lat[64];
    const std::size_t end = std::min(rows_.size(), next_ + kRowsPerPiece);
    for (; next_ < end; ++next_) {
      const storage::TelemetryRow& row = rows_[next_];
      out << row.seq << ',' << row.t_s << ',' << row.x_m << ',' << row.y_m << ',' << row.heading_rad
          << ',' << row.speed_mps << ',' << row.lateral_error_m << ',' << row.heading_error_rad
          << ',' << row.segment << ',';
      if (row.path_s_m) out << *row.path_s_m;  // empty in rows stored before robots reported it
      if (!projection_.empty()) {
        // A position that does not project (far outside the frame) leaves both cells empty.
        std::optional<std::pair<double, double>> ll = RoundedLonLat(projection_, row.x_m, row.y_m);
        if (ll) {
          std::snprintf(lon_lat, sizeof lon_lat, ",%.*f,%.*f", kLonLatDecimals, ll->first,
                        kLonLatDecimals, ll->second);
        }
        out << (ll ? lon_lat : ",,");
      }
      out << '\n';
    }
    *piece = out.str();
    return next_ < rows_.size() ? BodyStep::kMore : BodyStep::kDone;
  }

 private:
  const std::vector<storage::TelemetryRow> rows_;
  const std::string projection_;
  std::size_t next_ = 0;
};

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

  std::optional<RunSelection> selected = SelectRun(context, request, &problem);
  if (!selected) return problem;
  const int64_t mission_id = selected->mission.id;
  StatusOr<std::vector<storage::TelemetryRow>> rows = std::vector<storage::TelemetryRow>{};
  if (selected->run) rows = context.store().ReadTelemetry(selected->run->id, query);
  if (!rows.ok()) return StoreProblem(rows.status(), request);
  const bool full = static_cast<int64_t>(rows->size()) == *limit;
  const std::optional<int64_t> next_after_seq =
      full ? std::optional<int64_t>(rows->back().seq) : std::nullopt;
  const std::size_t read_count = rows->size();
  if (points) *rows = DownsampleLttb(std::move(*rows), static_cast<std::size_t>(*points));
  if (*media == kCsv) {
    StatusOr<std::string> projection = MissionProjection(context, mission_id);
    if (!projection.ok()) return StoreProblem(projection.status(), request);
    HttpResponse response;
    response.SetHeader("Content-Type", "text/csv; charset=utf-8");
    auto writer = std::make_shared<TelemetryCsvWriter>(std::move(*rows), std::move(*projection));
    response.body_producer = [writer](std::string& chunk) { return writer->Next(&chunk); };
    return response;
  }
  json samples = json::array();
  for (const storage::TelemetryRow& row : *rows) samples.push_back(TelemetryRowToJson(row));
  json out = {{"mission_id", mission_id},
              {"run_id", selected->run ? json(selected->run->id) : json()},
              {"samples", samples},
              {"next_after_seq", next_after_seq ? json(*next_after_seq) : json()}};
  if (points) out["downsampled_from"] = read_count;
  return JsonResponse(200, out.dump());
}

// A run's kept report when it has one; otherwise computed, and kept when the run has ended (a
// report of a live run would be out of date with its next sample).
HttpResponse GetReport(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<RunSelection> selected = SelectRun(context, request, &problem);
  if (!selected) return problem;
  std::optional<storage::RunRecord>& run = selected->run;
  if (run && run->report_json.empty() && storage::IsEnded(run->status)) {
    StatusOr<RunReport> report = ComputeRunReport(context.store(), selected->mission, &*run);
    if (!report.ok()) return StoreProblem(report.status(), request);
    // Refused when samples arrived meanwhile: then the report is served, not kept.
    if (context.store().SetRunReport(run->id, report->json, report->covered_sample_count).ok()) {
      StatusOr<storage::RunRecord> kept = context.store().GetRun(run->id);
      if (kept.ok()) *run = std::move(*kept);
    }
    if (run->report_json.empty()) return JsonResponse(200, report->json);
  }
  if (run && !run->report_json.empty()) {
    if (std::optional<HttpResponse> not_modified = NotModified(request, run->report_etag)) {
      return *not_modified;
    }
    HttpResponse response = JsonResponse(200, run->report_json);
    SetETag(&response, run->report_etag);
    return response;
  }
  StatusOr<RunReport> report =
      ComputeRunReport(context.store(), selected->mission, run ? &*run : nullptr);
  if (!report.ok()) return StoreProblem(report.status(), request);
  return JsonResponse(200, report->json);
}

}  // namespace

json MissionEnvelope(const storage::MissionRecord& record) {
  return {{"id", record.id},
          {"name", MissionName(record)},
          {"field_id", record.field_id},
          {"status", storage::MissionStatusName(record.status)},
          {"robot_id", record.robot_id.empty() ? json() : json(record.robot_id)},
          {"current_run_id", record.current_run_id > 0 ? json(record.current_run_id) : json()},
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
                     "sampled path as CSV (Accept: text/csv); path=none leaves the path "
                     "samples out of the JSON",
                     {200, 304, 400, 401, 403, 404, 406, 429, 503},
                     "",
                     "Mission",
                     {"path"},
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
  // The mission-level routes are about its current (latest) run; the run-level ones about the
  // run named.
  for (const auto& [path, run_name] :
       {std::pair<std::string, std::string>{"/v1/missions/{id}", "the latest run"},
        std::pair<std::string, std::string>{"/v1/missions/{id}/runs/{run}", "the run"}}) {
    routes->push_back(
        {"GET",
         path + "/telemetry",
         Role::kViewer,
         "Stored telemetry samples of " + run_name +
             " in seq order (JSON or CSV); downsample=lttb&points=N keeps N samples that "
             "preserve the lateral error's shape",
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
                       path + "/report",
                       Role::kViewer,
                       "Planned vs tracked, from " + run_name +
                           "'s telemetry: lengths, run time, errors on straights and turns, "
                           "sample gaps; kept once the run has ended (ETag)",
                       {200, 304, 401, 403, 404, 429, 503},
                       "",
                       "Report",
                       {},
                       [context](const RoutedRequest& r) { return GetReport(context, r); },
                       AlwaysHeavy});
  }
}

}  // namespace furrow::api
