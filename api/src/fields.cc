// The /v1/fields routes: create (native JSON, GeoJSON or a field file), list, read, delete.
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

// Field files by media type (field_import.h); other bodies are JSON.
struct FieldFileReader {
  const char* media_type;
  ApiResult<std::vector<FieldCandidate>> (*read)(std::string_view bytes);
};
constexpr FieldFileReader kFieldFileReaders[] = {
    {"application/zip", CandidatesFromZip},  // a Shapefile or a TASKDATA directory
    {"application/vnd.google-earth.kml+xml", CandidatesFromKml},
    {"application/vnd.google-earth.kmz", CandidatesFromKmz},
    {"application/geopackage+sqlite3", CandidatesFromGeoPackage},
    {"application/xml", CandidatesFromIsoxml},  // ISOXML TASKDATA.XML
    {"text/xml", CandidatesFromIsoxml},
};

const FieldFileReader* FileReaderFor(const RoutedRequest& request) {
  const std::string type = RequestMediaType(request);
  for (const FieldFileReader& reader : kFieldFileReaders) {
    if (type == reader.media_type) return &reader;
  }
  return nullptr;
}

std::vector<std::string> FieldMediaTypes() {
  std::vector<std::string> types = {"application/json", "application/geo+json"};
  for (const std::string& type : FieldFileMediaTypes()) types.push_back(type);
  return types;
}

// The field of a file body (the candidate ?feature= names, or its only one) as a record to
// store; nullopt with *problem set when there is none. Errors of the field itself name the
// candidate; their pointer is into its GeoJSON form, quoted in the detail.
std::optional<storage::FieldRecord> FieldRecordFromFile(const ServiceContext& context,
                                                        const RoutedRequest& request,
                                                        const FieldFileReader& reader,
                                                        HttpResponse* problem) {
  ApiResult<std::vector<FieldCandidate>> candidates = reader.read(request.http.body);
  if (!candidates.ok()) {
    *problem = InvalidProblem(candidates.error(), request);
    return std::nullopt;
  }
  auto choice = request.query.find("feature");
  ApiResult<FieldCandidate> chosen = ChooseFieldCandidate(
      std::move(candidates).value(),
      choice == request.query.end() ? std::nullopt : std::optional<std::string>(choice->second));
  if (!chosen.ok()) {
    *problem = InvalidProblem(chosen.error(), request);
    return std::nullopt;
  }
  ApiResult<GeoField> geo = FieldFromGeoJson(chosen->feature, context.options.field_limits);
  if (!geo.ok()) {
    ApiError error = geo.error();
    error.detail =
        chosen->source + " polygon \"" + chosen->label + "\" as GeoJSON, " + error.ToString();
    error.pointer = "";
    *problem = InvalidProblem(error, request);
    return std::nullopt;
  }
  storage::FieldRecord record;
  record.name = geo->field.name;
  record.field_json = FieldToJson(geo->field).dump();
  record.geojson = chosen->feature.dump();
  record.projection = geo->projection;
  record.source = chosen->source;
  return record;
}

// The field of a JSON body (native or a GeoJSON Feature) as a record to store; nullopt with
// *problem set when there is none.
std::optional<storage::FieldRecord> FieldRecordFromJson(const ServiceContext& context,
                                                        const RoutedRequest& request,
                                                        HttpResponse* problem) {
  std::optional<json> body = ReadJsonBody(request, FieldMediaTypes(), problem);
  if (!body) return std::nullopt;
  storage::FieldRecord record;
  const bool is_geojson = body->is_object() && body->contains("type");
  if (is_geojson) {
    ApiResult<GeoField> geo = FieldFromGeoJson(*body, context.options.field_limits);
    if (!geo.ok()) {
      *problem = InvalidProblem(geo.error(), request);
      return std::nullopt;
    }
    record.name = geo->field.name;
    record.field_json = FieldToJson(geo->field).dump();
    record.geojson = body->dump();
    record.projection = geo->projection;
    record.source = "geojson";
  } else {
    ApiResult<Field> field = FieldFromJson(*body, context.options.field_limits);
    if (!field.ok()) {
      *problem = InvalidProblem(field.error(), request);
      return std::nullopt;
    }
    record.name = field->name;
    record.field_json = FieldToJson(*field).dump();
    record.source = "native";
  }
  return record;
}

HttpResponse CreateField(const ServiceContext& context, const RoutedRequest& request) {
  auto create = [&](const storage::IdempotencyClaim* claim,
                    HttpResponse* problem) -> std::optional<storage::InsertOutcome> {
    const FieldFileReader* reader = FileReaderFor(request);
    std::optional<storage::FieldRecord> record =
        reader != nullptr ? FieldRecordFromFile(context, request, *reader, problem)
                          : FieldRecordFromJson(context, request, problem);
    if (!record) return std::nullopt;
    StatusOr<storage::InsertOutcome> outcome =
        context.store().InsertField(std::move(*record), claim);
    if (!outcome.ok()) {
      *problem = StoreProblem(outcome.status(), request);
      return std::nullopt;
    }
    return *outcome;
  };
  auto respond = [&](int64_t id) {
    StatusOr<storage::FieldRecord> stored = context.store().GetField(id);
    if (!stored.ok()) return StoreProblem(stored.status(), request);
    return FieldResponse(201, *stored);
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

}  // namespace

std::vector<std::string> FieldFileMediaTypes() {
  std::vector<std::string> types;
  for (const FieldFileReader& reader : kFieldFileReaders) types.push_back(reader.media_type);
  return types;
}

void AddFieldRoutes(const ServiceContext& context, std::vector<Route>* routes) {
  using storage::Role;
  routes->push_back({"POST",
                     "/v1/fields",
                     Role::kOperator,
                     "Create a field from native field JSON, a GeoJSON Polygon Feature (WGS84) or "
                     "a field file: zipped Shapefile, KML, KMZ, GeoPackage, ISOXML TASKDATA",
                     {201, 400, 401, 403, 413, 415, 422},
                     "FieldInput",
                     "Field",
                     {"feature"},
                     [context](const RoutedRequest& r) { return CreateField(context, r); }});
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
