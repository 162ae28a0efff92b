// The /v1/fields routes: create (native JSON, GeoJSON and the formats of field_import.h), list,
// read, delete.
#include "api/codec.h"
#include "api/field_import.h"
#include "api/geojson.h"
#include "routes.h"

namespace furrow::api {
namespace {

using nlohmann::json;

json FieldResource(const storage::FieldRecord& record) {
  json resource = {{"id", record.id},
                   {"name", record.name},
                   {"created_at", IsoTime(record.created_unix_ms)},
                   {"source", record.source},
                   {"field", json::parse(record.field_json)}};
  ApiResult<Field> field = FieldFromJsonUnchecked(resource["field"]);
  if (field.ok()) {
    StatusOr<ValidField> valid = ValidateField(*field);
    if (valid.ok()) resource["area_m2"] = valid->free_area_m2;
  }
  if (!record.geojson.empty()) {
    resource["geojson"] = json::parse(record.geojson);
    resource["projection"] = record.projection;
    for (const GeoWarning& warning : FieldGeoJsonWarnings(resource["geojson"])) {
      resource["warnings"].push_back({{"pointer", warning.pointer}, {"detail", warning.detail}});
    }
  }
  return resource;
}

HttpResponse FieldResponse(int status, const storage::FieldRecord& record) {
  HttpResponse response = JsonResponse(status, FieldResource(record).dump());
  SetETag(&response, record.etag);
  if (status == 201) response.SetHeader("Location", "/v1/fields/" + std::to_string(record.id));
  return response;
}

// What POST /v1/fields asks for in its query: one candidate (?feature=, optional) or all of them
// (?all=true).
struct FieldChoice {
  std::optional<std::string> feature;
  bool all = false;
};

std::optional<FieldChoice> ReadFieldChoice(const RoutedRequest& request, HttpResponse* problem) {
  FieldChoice choice;
  if (auto feature = request.query.find("feature"); feature != request.query.end()) {
    choice.feature = feature->second;
  }
  if (auto all = request.query.find("all"); all != request.query.end()) {
    if (all->second != "true" && all->second != "false") {
      *problem = ProblemResponse(400, "all must be true or false, not \"" + all->second + "\"",
                                 request.http.target);
      return std::nullopt;
    }
    choice.all = all->second == "true";
  }
  if (choice.all && choice.feature) {
    *problem = ProblemResponse(400,
                               "feature and all=true cannot be combined: choose one polygon "
                               "or take them all",
                               request.http.target);
    return std::nullopt;
  }
  return choice;
}

std::optional<storage::FieldRecord> NativeRecord(const ServiceContext& context,
                                                 const RoutedRequest& request,
                                                 const nlohmann::json& body,
                                                 HttpResponse* problem) {
  ApiResult<Field> field = FieldFromJson(body, context.options.field_limits);
  if (!field.ok()) {
    *problem = InvalidProblem(field.error(), request);
    return std::nullopt;
  }
  storage::FieldRecord record;
  record.name = field->name;
  record.field_json = FieldToJson(*field).dump();
  record.source = "native";
  return record;
}

std::optional<storage::FieldRecord> CandidateRecord(const ServiceContext& context,
                                                    const RoutedRequest& request,
                                                    const FieldCandidate& candidate,
                                                    HttpResponse* problem) {
  ApiResult<GeoField> geo = CandidateField(candidate, context.options.field_limits);
  if (!geo.ok()) {
    *problem = InvalidProblem(geo.error(), request);
    return std::nullopt;
  }
  storage::FieldRecord record;
  record.name = geo->field.name;
  record.field_json = FieldToJson(geo->field).dump();
  record.geojson = candidate.feature.dump();
  record.projection = geo->projection;
  record.source = candidate.source;
  return record;
}

// The fields a POST /v1/fields body makes, in order: read by the format its Content-Type names,
// then chosen as the query asks. Nothing is stored here.
std::optional<std::vector<storage::FieldRecord>> ReadFieldRecords(const ServiceContext& context,
                                                                  const RoutedRequest& request,
                                                                  const FieldChoice& choice,
                                                                  HttpResponse* problem) {
  std::vector<std::string> media_types;
  for (const FieldFormat& format : FieldFormats()) media_types.emplace_back(format.media_type);
  std::optional<std::string> media = RequireMediaType(request, media_types, problem);
  if (!media) return std::nullopt;
  const FieldFormat& format = *FindFieldFormat(*media);
  ApiResult<FieldCandidates> found = format.read(request.http.body);
  if (!found.ok()) {
    *problem =
        format.json ? BodyProblem(found.error(), request) : InvalidProblem(found.error(), request);
    return std::nullopt;
  }
  std::vector<storage::FieldRecord> records;
  if (found->native) {
    if (choice.feature) {
      *problem = InvalidProblem({StatusCode::kInvalidArgument, "",
                                 "?feature= chooses among the polygons of a file; this body is "
                                 "native field JSON, one field"},
                                request);
      return std::nullopt;
    }
    std::optional<storage::FieldRecord> record =
        NativeRecord(context, request, *found->native, problem);
    if (!record) return std::nullopt;
    records.push_back(std::move(*record));
    return records;
  }
  std::vector<FieldCandidate> chosen;
  if (choice.all) {
    if (found->candidates.empty()) {
      *problem = InvalidProblem(NoCandidateError(*found), request);
      return std::nullopt;
    }
    chosen = std::move(found->candidates);
  } else {
    ApiResult<FieldCandidate> one = ChooseCandidate(*found, choice.feature);
    if (!one.ok()) {
      *problem = InvalidProblem(one.error(), request);
      return std::nullopt;
    }
    chosen.push_back(std::move(one).value());
  }
  for (const FieldCandidate& candidate : chosen) {
    std::optional<storage::FieldRecord> record =
        CandidateRecord(context, request, candidate, problem);
    if (!record) return std::nullopt;
    records.push_back(std::move(*record));
  }
  return records;
}

HttpResponse CreateField(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<FieldChoice> choice = ReadFieldChoice(request, &problem);
  if (!choice) return problem;
  // Read once, by the insert or by a replay of ?all=true (which needs to know how many fields
  // the first request made).
  std::optional<std::vector<storage::FieldRecord>> records;
  auto read = [&](HttpResponse* read_problem) {
    if (!records) records = ReadFieldRecords(context, request, *choice, read_problem);
    return records.has_value();
  };
  auto create = [&](const storage::IdempotencyClaim* claim,
                    HttpResponse* create_problem) -> std::optional<storage::InsertOutcome> {
    if (!read(create_problem)) return std::nullopt;
    StatusOr<storage::InsertOutcome> outcome = context.store().InsertFields(*records, claim);
    if (!outcome.ok()) {
      *create_problem = StoreProblem(outcome.status(), request);
      return std::nullopt;
    }
    return *outcome;
  };
  auto respond = [&](int64_t id) {
    if (!choice->all) {
      StatusOr<storage::FieldRecord> stored = context.store().GetField(id);
      if (!stored.ok()) return StoreProblem(stored.status(), request);
      return FieldResponse(201, *stored);
    }
    HttpResponse read_problem;
    if (!read(&read_problem)) return read_problem;
    // The batch has consecutive ids from `id`; one deleted since is left out.
    json fields = json::array();
    for (std::size_t i = 0; i < records->size(); ++i) {
      StatusOr<storage::FieldRecord> stored =
          context.store().GetField(id + static_cast<int64_t>(i));
      if (stored.ok()) {
        fields.push_back(FieldResource(*stored));
      } else if (stored.status().code() != StatusCode::kNotFound) {
        return StoreProblem(stored.status(), request);
      }
    }
    return JsonResponse(201, json{{"fields", std::move(fields)}}.dump());
  };
  return IdempotentCreate(context, request, create, respond);
}

HttpResponse ListFields(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<storage::ListQuery> page = ReadPage(context, request, &problem);
  if (!page) return problem;
  StatusOr<std::vector<storage::FieldRecord>> fields = context.store().ListFields(*page);
  if (!fields.ok()) return StoreProblem(fields.status(), request);
  json items = json::array();
  for (const storage::FieldRecord& record : *fields) {
    json item = FieldResource(record);
    item.erase("geojson");  // the list stays light; GET /v1/fields/{id} has everything
    items.push_back(std::move(item));
  }
  const std::string next =
      NextPageToken(fields->empty() ? 0 : fields->back().id, fields->size(), page->limit);
  json out = {{"fields", items}, {"next_page_token", next.empty() ? json() : json(next)}};
  return JsonResponse(200, out.dump());
}

HttpResponse GetField(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<int64_t> id = PathId(request, &problem);
  if (!id) return problem;
  StatusOr<storage::FieldRecord> record = context.store().GetField(*id);
  if (!record.ok()) return StoreProblem(record.status(), request);
  if (auto not_modified = NotModified(request, record->etag)) return *not_modified;
  return FieldResponse(200, *record);
}

HttpResponse DeleteField(const ServiceContext& context, const RoutedRequest& request) {
  HttpResponse problem;
  std::optional<int64_t> id = PathId(request, &problem);
  if (!id) return problem;
  Status status = context.store().DeleteField(*id);
  if (!status.ok()) return StoreProblem(status, request);
  HttpResponse response;
  response.status = 204;
  return response;
}

// Field files (GDAL formats, ISOXML) take up to tens of milliseconds at the vertex limit, so the
// worker pool reads them; JSON bodies are read on the I/O thread.
bool ReadsFieldFile(const HttpRequest& request) {
  const FieldFormat* format = FindFieldFormat(MediaType(request.Header("content-type")));
  return format != nullptr && !format->json;
}

}  // namespace

void AddFieldRoutes(const ServiceContext& context, std::vector<Route>* routes) {
  using storage::Role;
  routes->push_back({"POST",
                     "/v1/fields",
                     Role::kOperator,
                     "Create a field from native field JSON, GeoJSON (WGS84: a Polygon or "
                     "MultiPolygon Feature, or a FeatureCollection) or a field file (zipped "
                     "Shapefile, KML, KMZ, GeoPackage, ISOXML TASKDATA); ?feature= (a name or "
                     "index) "
                     "chooses one polygon, ?all=true makes one field per polygon in one "
                     "transaction and answers {\"fields\": [...]}",
                     {201, 400, 401, 403, 413, 415, 422},
                     "FieldInput",
                     "FieldCreated",
                     {"feature", "all"},
                     [context](const RoutedRequest& r) { return CreateField(context, r); },
                     ReadsFieldFile});
  routes->push_back({"GET",
                     "/v1/fields",
                     Role::kViewer,
                     "List fields, oldest first",
                     {200, 400, 401, 403},
                     "",
                     "FieldList",
                     {"page_size", "page_token"},
                     [context](const RoutedRequest& r) { return ListFields(context, r); }});
  routes->push_back({"GET",
                     "/v1/fields/{id}",
                     Role::kViewer,
                     "Read a field",
                     {200, 304, 401, 403, 404},
                     "",
                     "Field",
                     {},
                     [context](const RoutedRequest& r) { return GetField(context, r); }});
  routes->push_back({"DELETE",
                     "/v1/fields/{id}",
                     Role::kOperator,
                     "Delete a field with its missions and telemetry (409 while a mission on it "
                     "is active)",
                     {204, 401, 403, 404, 409},
                     "",
                     "",
                     {},
                     [context](const RoutedRequest& r) { return DeleteField(context, r); }});
}

}  // namespace furrow::api
