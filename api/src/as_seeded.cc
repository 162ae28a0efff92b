// The as-seeded map of a mission's stored telemetry (engine/as_seeded.h): the report's
// "as_seeded" member and GET /v1/missions/{id}/as-seeded, the as-applied export as GeoJSON.
#include "engine/as_seeded.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <set>

#include "api/codec.h"
#include "api/geojson.h"
#include "routes.h"

namespace furrow::api {
namespace {

using nlohmann::json;

constexpr char kGeoJson[] = "application/geo+json";
constexpr double kM2PerHa = 1e4;

// The stored telemetry an as-seeded map covers: a run's and that of the runs it resumes,
// oldest first, one entry per run.
struct SeededRuns {
  std::vector<int64_t> run_ids;
  std::vector<std::vector<storage::TelemetryRow>> rows;  // parallel to run_ids

  bool empty() const {
    for (const auto& run_rows : rows) {
      if (!run_rows.empty()) return false;
    }
    return true;
  }
};

// `run` (whose rows are given) and the runs it resumes: its resumed_from_run_id chain, within
// its mission (a run that is gone, or seen twice, ends it).
StatusOr<SeededRuns> ReadSeededRuns(storage::Store& store, const storage::RunRecord* run,
                                    std::vector<storage::TelemetryRow> rows) {
  SeededRuns chain;
  if (run == nullptr) return chain;
  chain.run_ids.push_back(run->id);
  chain.rows.push_back(std::move(rows));
  std::set<int64_t> seen = {run->id};
  for (int64_t from = run->resumed_from_run_id; from > 0 && seen.insert(from).second;) {
    StatusOr<storage::RunRecord> earlier = store.GetRun(from);
    if (!earlier.ok() || earlier->mission_id != run->mission_id) break;
    storage::TelemetryQuery all;
    all.limit = INT_MAX;
    StatusOr<std::vector<storage::TelemetryRow>> read = store.ReadTelemetry(earlier->id, all);
    if (!read.ok()) return read.status();
    chain.run_ids.push_back(earlier->id);
    chain.rows.push_back(std::move(*read));
    from = earlier->resumed_from_run_id;
  }
  std::reverse(chain.run_ids.begin(), chain.run_ids.end());
  std::reverse(chain.rows.begin(), chain.rows.end());
  return chain;
}

// The tool's state at each stored pose: down on the segments the robot was tracking that work
// the ground (a row naming no segment of the mission has it up). A non-finite pose between two
// runs keeps each run a stretch of its own: the ground a resumed run drives again (the overlap
// back from where the earlier one stopped) counts as seeded twice, and no piece joins the
// earlier run's last pose to the later one's first.
std::vector<SeedingPose> TrackedSeedingPoses(const Mission& mission, const SeededRuns& runs) {
  std::vector<SeedingPose> poses;
  std::size_t count = runs.rows.size();
  for (const auto& run_rows : runs.rows) count += run_rows.size();
  poses.reserve(count);
  const int segments = static_cast<int>(mission.segments.size());
  const double gap = std::numeric_limits<double>::quiet_NaN();
  for (const auto& run_rows : runs.rows) {
    if (!poses.empty()) poses.push_back({Pose2D{gap, gap, 0}, false});
    for (const storage::TelemetryRow& row : run_rows) {
      const bool known = row.segment >= 0 && row.segment < segments;
      poses.push_back({Pose2D{row.x_m, row.y_m, row.heading_rad},
                       known && IsToolDown(mission.segments[row.segment].type)});
    }
  }
  return poses;
}

struct MissionMap {
  AsSeededMap map;
  double tool_width_m = 0;
  std::string projection;
  std::vector<int64_t> run_ids;  // the runs mapped, oldest first
};

// The map of the rows on the mission's field: the tool is the mission's working width, the
// grid runs along its swaths, and the intended area is what its path covers.
StatusOr<MissionMap> BuildMap(storage::Store& store, const storage::MissionRecord& record,
                              const Mission& mission, const SeededRuns& runs) {
  StatusOr<storage::FieldRecord> stored = store.GetField(record.field_id);
  if (!stored.ok()) return stored.status();
  ApiResult<Field> field = FieldFromJson(json::parse(stored->field_json, nullptr, false));
  StatusOr<ValidField> valid =
      field.ok() ? ValidateField(*field) : StatusOr<ValidField>(Status::Internal(""));
  if (!valid.ok()) {
    return Status::Internal("stored field " + std::to_string(record.field_id) + " is invalid");
  }
  AsSeededParams params;
  params.tool_width_m = mission.params.swath_width_m;
  params.grid_angle_rad = mission.params.sweep_angle_deg.value_or(0) * M_PI / 180;
  StatusOr<AsSeededMap> map = MapAsSeeded(TrackedSeedingPoses(mission, runs), valid->free_space,
                                          params, PlannedSeedingPoses(mission));
  if (!map.ok()) return Status::Internal(map.status().message());
  return MissionMap{std::move(map).value(), params.tool_width_m, stored->projection, runs.run_ids};
}

double Rounded(double value, double scale) {
  return std::round(value * scale) / scale;
}

// An area in m2 (to 0.01), ha (to 1e-4) and percent of the field's free area (to 0.01).
json AreaJson(double area_m2, double free_area_m2) {
  const double percent = free_area_m2 > 0 ? 100 * area_m2 / free_area_m2 : 0;
  return {{"m2", Rounded(area_m2, 100)},
          {"ha", Rounded(area_m2 / kM2PerHa, 1e4)},
          {"percent_of_field", Rounded(percent, 100)}};
}

json SkipJson(const std::optional<Skip>& skip, std::string_view projection) {
  if (!skip) return json();
  json out = {{"width_m", Rounded(skip->width_m, 1e4)},
              {"x_m", Rounded(skip->place.x(), 1e4)},
              {"y_m", Rounded(skip->place.y(), 1e4)}};
  if (auto lon_lat = RoundedLonLat(projection, skip->place.x(), skip->place.y())) {
    out["lon"] = lon_lat->first;
    out["lat"] = lon_lat->second;
  }
  return out;
}

json SummaryJson(const MissionMap& m) {
  const AsSeededMap& map = m.map;
  return {{"tool_width_m", m.tool_width_m},
          {"resolution_m", map.resolution_m},
          {"field_free_area_m2", Rounded(map.free_area_m2, 100)},
          {"intended_m2", Rounded(map.intended_area_m2, 100)},
          {"seeded", AreaJson(map.seeded_m2, map.free_area_m2)},
          {"missed", AreaJson(map.missed_m2, map.free_area_m2)},
          {"seeded_twice", AreaJson(map.seeded_twice_m2, map.free_area_m2)},
          {"largest_skip", SkipJson(map.largest_skip, m.projection)},
          {"runs", m.run_ids}};
}

HttpResponse GetAsSeeded(const ServiceContext& context, const RoutedRequest& request) {
  if (!Negotiate(request.http, {kGeoJson})) {
    return ProblemResponse(406, "the as-seeded map is served as application/geo+json",
                           request.http.target);
  }
  const auto frame = request.query.find("frame");
  const bool local = frame != request.query.end() && frame->second == "local";
  if (frame != request.query.end() && !local && frame->second != "lonlat") {
    return ProblemResponse(400, "frame must be lonlat (the default) or local", request.http.target);
  }
  HttpResponse problem;
  std::optional<RunSelection> selected = SelectRun(context, request, &problem);
  if (!selected) return problem;
  const storage::MissionRecord& record = selected->mission;
  ApiResult<Mission> mission = MissionFromJson(json::parse(record.document, nullptr, false));
  if (!mission.ok()) return ProblemResponse(500, "stored mission is invalid", request.http.target);
  std::vector<storage::TelemetryRow> rows;
  if (selected->run) {
    storage::TelemetryQuery all;
    all.limit = INT_MAX;
    StatusOr<std::vector<storage::TelemetryRow>> read =
        context.store().ReadTelemetry(selected->run->id, all);
    if (!read.ok()) return StoreProblem(read.status(), request);
    rows = std::move(*read);
  }
  const storage::RunRecord* run = selected->run ? &*selected->run : nullptr;
  StatusOr<SeededRuns> runs = ReadSeededRuns(context.store(), run, std::move(rows));
  if (!runs.ok()) return StoreProblem(runs.status(), request);
  if (runs->empty()) {
    return ProblemResponse(409,
                           "mission " + std::to_string(record.id) +
                               " has no telemetry: nothing has been seeded to map yet (dispatch "
                               "it to a robot first)",
                           request.http.target);
  }
  StatusOr<MissionMap> map = BuildMap(context.store(), record, *mission, *runs);
  if (!map.ok()) return StoreProblem(map.status(), request);
  const json summary = SummaryJson(*map);
  const AsSeededMap& m = map->map;
  const std::pair<const char*, const MultiPolygon*> layers[] = {
      {"seeded", &m.seeded}, {"missed", &m.missed}, {"seeded_twice", &m.seeded_twice}};
  std::vector<GeoJsonArea> areas;
  for (const auto& [layer, polygons] : layers) {
    json properties = summary[layer];
    properties["layer"] = layer;
    areas.push_back({*polygons, std::move(properties)});
  }
  ApiResult<json> collection = AreasToGeoJson(areas, local ? "" : map->projection);
  if (!collection.ok()) {
    return ProblemResponse(500, collection.error().detail, request.http.target);
  }
  (*collection)["mission_id"] = record.id;
  (*collection)["as_seeded"] = summary;
  return JsonResponse(200, collection->dump(), kGeoJson);
}

}  // namespace

StatusOr<json> AsSeededSummary(storage::Store& store, const storage::MissionRecord& record,
                               const Mission& mission, const storage::RunRecord* run,
                               std::vector<storage::TelemetryRow> rows) {
  StatusOr<SeededRuns> runs = ReadSeededRuns(store, run, std::move(rows));
  if (!runs.ok()) return runs.status();
  if (runs->empty()) return json();
  StatusOr<MissionMap> map = BuildMap(store, record, mission, *runs);
  if (!map.ok()) return map.status();
  return SummaryJson(*map);
}

void AddAsSeededRoutes(const ServiceContext& context, std::vector<Route>* routes) {
  // The mission-level route maps its current (latest) run; the run-level one the run named.
  for (const auto& [path, run_name] :
       {std::pair<std::string, std::string>{"/v1/missions/{id}", "the latest run"},
        std::pair<std::string, std::string>{"/v1/missions/{id}/runs/{run}", "the run"}}) {
    routes->push_back(
        {"GET",
         path + "/as-seeded",
         storage::Role::kViewer,
         "The as-seeded (as-applied) map from the stored telemetry of " + run_name +
             ": the seeded, missed and seeded-twice areas as GeoJSON MultiPolygons, [lon, lat] "
             "for a field posted as GeoJSON (frame=local: the field's local metres, as the "
             "dashboard draws them)",
         {200, 400, 401, 403, 404, 406, 409, 429, 503},
         "",
         "",
         {"frame"},
         [context](const RoutedRequest& r) { return GetAsSeeded(context, r); },
         AlwaysHeavy,
         {{kGeoJson, "AsSeededFeatureCollection", ""}}});
  }
}

}  // namespace furrow::api
