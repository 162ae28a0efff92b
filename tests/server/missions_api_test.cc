// /v1/missions against a real furrowd: planning, listing with filters, the JSON / GeoJSON / CSV
// representations, idempotent POST, telemetry reads and the report computed from stored
// samples.
#include <cmath>
#include <sstream>

#include "api/codec.h"
#include "api/geojson.h"
#include "engine/body_clearance.h"
#include "engine/coverage.h"
#include "engine/field.h"
#include "engine/metrics.h"
#include "engine/simulation.h"
#include "server/api_fixture.h"
#include "server/run_support.h"
#include "storage/store.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

class MissionsApiTest : public ApiTest {
 protected:
  // Simulates the stored mission with the engine and stores the run as telemetry, skipping the
  // seqs in `skip`. Returns the simulated run.
  SimulationResult StoreSimulatedRun(int64_t mission_id, const std::set<int64_t>& skip = {}) {
    ClientResponse read = Call("GET", "/v1/missions/" + std::to_string(mission_id), viewer_);
    api::ApiResult<Mission> mission = api::MissionFromJson(Json(read));
    EXPECT_TRUE(mission.ok());
    // The agent's controller on the car-like plant, as a dispatched robot runs it.
    SimulationConfig config;
    config.controller = *ParseController(kDefaultControllerName);
    StatusOr<SimulationResult> run = Simulate(*mission, config);
    EXPECT_TRUE(run.ok()) << run.status().ToString();
    std::unique_ptr<storage::Store> store = OpenStore();
    std::vector<storage::TelemetryRow> rows;
    for (std::size_t i = 0; i < run->samples.size(); ++i) {
      if (skip.count(static_cast<int64_t>(i))) continue;
      const SimSample& s = run->samples[i];
      rows.push_back({mission_id, static_cast<int64_t>(i), s.t_s, s.pose.x_m, s.pose.y_m,
                      s.pose.theta_rad, s.speed_mps, s.lateral_error_m, s.heading_error_rad,
                      s.segment, s.ref_s_m});
    }
    furrow::testing::StoreEndedRun(*store, mission_id, std::move(rows));
    return std::move(run).value();
  }
};

TEST_F(MissionsApiTest, PlanStoresTheMissionWithTheRequestedParameters) {
  const int64_t field = CreateField(PaperFieldJson());
  ClientResponse created = Call("POST", "/v1/missions", operator_,
                                json{{"field_id", field},
                                     {"swath_width_m", 0.5},
                                     {"sweep_angle_deg", 90},
                                     {"order", "ga"},
                                     {"seed", 7},
                                     {"cruise_speed_mps", 0.5}}
                                    .dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const json mission = Json(created);
  EXPECT_EQ(created.Header("Location"), "/v1/missions/" + mission["id"].dump());
  EXPECT_EQ(mission["status"], "planned");
  EXPECT_EQ(mission["field_id"], field);
  EXPECT_TRUE(mission["robot_id"].is_null());
  EXPECT_EQ(mission["params"]["swath_width_m"], 0.5);
  EXPECT_EQ(mission["params"]["sweep_angle_deg"], 90);
  EXPECT_EQ(mission["params"]["seed"], 7);
  EXPECT_EQ(mission["params"]["robot"]["cruise_speed_mps"], 0.5);
  // The workable area: the free area less the band the body's clearance keeps the tool out of.
  // At this 0.5 m swath and 90 degree sweep the rows beside the obstacles' long sides leave a
  // strip unworked: 94.9 % (docs/planner.md, "The body invariant").
  const MultiPolygon workable = WorkableArea(
      ValidateField(*api::FieldFromJson(mission["field"]))->free_space, RobotParams{}, 0.5);
  EXPECT_GE(
      MeasureCoverage(workable, api::MissionFromJson(mission)->segments, 0.5 / 2).coverage_ratio,
      0.94);
  EXPECT_GE(mission["stats"]["min_clearance_m"].get<double>(),
            RobotParams{}.clearance_m - kBodyClearanceToleranceM);
  EXPECT_EQ(mission["path"].size(), mission["speeds_mps"].size());
  EXPECT_EQ(mission["field"]["name"], "paper-field");
  // The stored document is a valid mission for the engine (the agent will read it).
  EXPECT_TRUE(api::MissionFromJson(mission).ok());
}

TEST_F(MissionsApiTest, DefaultsAreThePlannersAndAutoAngleIsAccepted) {
  const int64_t field = CreateField(PaperFieldJson());
  ClientResponse plain = Call("POST", "/v1/missions", operator_, json{{"field_id", field}}.dump());
  ASSERT_EQ(plain.status, 201) << plain.body;
  EXPECT_EQ(Json(plain)["params"], api::PlanParamsToJson(PlanParams{}));
  ClientResponse automatic = Call("POST", "/v1/missions", operator_,
                                  json{{"field_id", field}, {"sweep_angle_deg", "auto"}}.dump());
  EXPECT_EQ(automatic.status, 201) << automatic.body;
}

TEST_F(MissionsApiTest, UnplannableFieldIs422WithTheReasonAndStoresNothing) {
  // A 0.4 m wide strip: the 0.3 m robot cannot turn in it with a 0.5 m turn radius.
  const int64_t field =
      CreateField(R"({"name":"strip","boundary":[[0,0],[30,0],[30,0.4],[0,0.4]]})");
  ExpectProblem(Call("POST", "/v1/missions", operator_,
                     json{{"field_id", field}, {"swath_width_m", 0.5}}.dump()),
                422, "", "cannot be planned");
  EXPECT_EQ(Count("missions"), 0u);
}

TEST_F(MissionsApiTest, PlanningWorkLimitIs422NotInsufficientStorage) {
  // 10000 x 100000 GA generations on the paper's 5 cells exceed PlanLimits'
  // max_ga_cell_evaluations: the engine's kResourceExhausted is the request's fault (422, the
  // limit named), not the store's disk (507).
  const int64_t field = CreateField(PaperFieldJson());
  ExpectProblem(
      Call("POST", "/v1/missions", operator_,
           json{{"field_id", field}, {"ga_population", 10000}, {"ga_generations", 100000}}.dump()),
      422, "", "cell-order GA");
  EXPECT_EQ(Count("missions"), 0u);
}

TEST_F(MissionsApiTest, ListFiltersByFieldAndStatus) {
  const int64_t a = CreateField(PaperFieldJson());
  const int64_t b = CreateField(PaperFieldJson());
  const int64_t m1 = CreateMission(a);
  CreateMission(a);
  const int64_t m3 = CreateMission(b);
  ASSERT_TRUE(OpenStore()->UpdateMissionStatus(m3, storage::MissionStatus::kCancelled).ok());
  json by_field = Json(Call("GET", "/v1/missions?field_id=" + std::to_string(a), viewer_));
  ASSERT_EQ(by_field["missions"].size(), 2u);
  EXPECT_EQ(by_field["missions"][0]["id"], m1);
  EXPECT_FALSE(by_field["missions"][0].contains("path"));
  json cancelled = Json(Call("GET", "/v1/missions?status=cancelled", viewer_));
  ASSERT_EQ(cancelled["missions"].size(), 1u);
  EXPECT_EQ(cancelled["missions"][0]["id"], m3);
  json page = Json(Call("GET", "/v1/missions?page_size=2", viewer_));
  EXPECT_EQ(page["missions"].size(), 2u);
  EXPECT_FALSE(page["next_page_token"].is_null());
  ExpectProblem(Call("GET", "/v1/missions?status=flying", viewer_), 400, "", "status");
  ExpectProblem(Call("GET", "/v1/missions?field_id=abc", viewer_), 400, "", "field_id");
}

TEST_F(MissionsApiTest, ANamedMissionShowsItsNameInTheResourceAndTheList) {
  const int64_t field = CreateField(PaperFieldJson());
  const std::string name = "Weizen Süd – Drillen 2026";  // 24 characters, 28 bytes
  ClientResponse created =
      Call("POST", "/v1/missions", operator_,
           json{{"field_id", field}, {"name", name}, {"swath_width_m", 0.5}}.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const json mission = Json(created);
  EXPECT_EQ(mission["name"], name);
  EXPECT_EQ(Json(Call("GET", "/v1/missions/" + mission["id"].dump(), viewer_))["name"], name);
  // The name is the request's, not a plan parameter.
  EXPECT_FALSE(mission["params"].contains("name"));
  const int64_t unnamed = CreateMission(field);
  const json list = Json(Call("GET", "/v1/missions", viewer_));
  ASSERT_EQ(list["missions"].size(), 2u);
  const json& item = list["missions"][0];
  EXPECT_EQ(item["name"], name);
  EXPECT_TRUE(list["missions"][1]["name"].is_null());
  EXPECT_EQ(list["missions"][1]["id"], unnamed);
  // The list's key parameters are the mission document's, without its heavy members.
  EXPECT_EQ(item["field_name"], "paper-field");
  EXPECT_EQ(item["params"], mission["params"]);
  EXPECT_EQ(item["stats"], mission["stats"]);
  EXPECT_EQ(item["params"]["swath_width_m"], 0.5);
  for (const char* heavy : {"path", "speeds_mps", "segments", "cells", "field", "order"}) {
    EXPECT_FALSE(item.contains(heavy)) << heavy;
  }
}

TEST_F(MissionsApiTest, ABadMissionNameIs422AtNameAndStoresNothing) {
  const int64_t field = CreateField(PaperFieldJson());
  const auto post = [&](const json& name) {
    return Call("POST", "/v1/missions", operator_,
                json{{"field_id", field}, {"name", name}}.dump());
  };
  ExpectProblem(post(7), 422, "/name", "must be a string");
  ExpectProblem(post(nullptr), 422, "/name", "must be a string");
  ExpectProblem(post(""), 422, "/name", "must not be empty");
  ExpectProblem(post(std::string(api::kMissionNameRule.max_chars + 1, 'n')), 422, "/name",
                "longer than 120 characters");
  ExpectProblem(post("north\nfield"), 422, "/name", "U+000A is character 6");
  ExpectProblem(post("tab\there"), 422, "/name", "U+0009");
  ExpectProblem(post("del\x7f"), 422, "/name", "U+007F");
  ExpectProblem(post("c1 \u0085"), 422, "/name", "U+0085");
  EXPECT_EQ(Count("missions"), 0u);
  // The bounds are characters, not bytes: 120 two-byte characters are a good name.
  std::string longest;
  for (std::size_t i = 0; i < api::kMissionNameRule.max_chars; ++i) longest += "ü";
  EXPECT_EQ(post(longest).status, 201);
  EXPECT_EQ(post("x").status, 201);
}

TEST_F(MissionsApiTest, MissionAsGeoJsonIsInLonLatForAGeoJsonField) {
  ClientResponse field = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump());
  ASSERT_EQ(field.status, 201) << field.body;
  const int64_t mission = CreateMission(Json(field)["id"].get<int64_t>());
  const std::string target = "/v1/missions/" + std::to_string(mission);
  ClientResponse geo = Call("GET", target, viewer_, "", {{"Accept", "application/geo+json"}});
  ASSERT_EQ(geo.status, 200) << geo.body;
  EXPECT_EQ(geo.Header("Content-Type"), "application/geo+json");
  const json collection = Json(geo);
  EXPECT_EQ(collection["type"], "FeatureCollection");
  ASSERT_FALSE(collection["features"].empty());
  for (const json& feature : collection["features"]) {
    const json& geometry = feature["geometry"];
    const json& first = geometry["type"] == "LineString" ? geometry["coordinates"][0]
                                                         : geometry["coordinates"][0][0];
    EXPECT_NEAR(first[0].get<double>(), 11.0, 0.001) << feature.dump().substr(0, 200);
    EXPECT_NEAR(first[1].get<double>(), 48.0, 0.001);
  }
  // The segment features are runs that cover the document's segments in order, fewer features
  // than segments (a turn's arcs are one run).
  ClientResponse plain = Call("GET", target, viewer_);
  const json document = Json(plain);
  const json& segments = document["segments"];
  std::size_t next = 0, runs = 0;
  for (const json& feature : collection["features"]) {
    const json& props = feature["properties"];
    if (props["layer"] != "segment") continue;
    ++runs;
    EXPECT_EQ(props["first_index"], next);
    EXPECT_EQ(props["segments"].get<std::size_t>(),
              props["last_index"].get<std::size_t>() - next + 1);
    next = props["last_index"].get<std::size_t>() + 1;
  }
  EXPECT_EQ(next, segments.size());
  EXPECT_LT(runs, segments.size());
  // Each representation has its own ETag.
  EXPECT_NE(plain.Header("ETag"), geo.Header("ETag"));
  EXPECT_EQ(Call("GET", target, viewer_, "",
                 {{"Accept", "application/geo+json"}, {"If-None-Match", geo.Header("ETag")}})
                .status,
            304);
}

TEST_F(MissionsApiTest, MissionAsCsvHasOneRowPerPathSample) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  const std::string target = "/v1/missions/" + std::to_string(mission);
  const json document = Json(Call("GET", target, viewer_));
  ClientResponse csv = Call("GET", target, viewer_, "", {{"Accept", "text/csv"}});
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.Header("Content-Type").rfind("text/csv", 0), 0u);
  const std::size_t lines = std::count(csv.body.begin(), csv.body.end(), '\n');
  EXPECT_EQ(lines, document["path"].size() + 1);  // plus the header
  EXPECT_EQ(csv.body.rfind("i,x_m,y_m", 0), 0u);
  ExpectProblem(Call("GET", target, viewer_, "", {{"Accept", "image/png"}}), 406);
}

TEST_F(MissionsApiTest, MissionETagAnswers304AndChangesWithTheStatus) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  const std::string target = "/v1/missions/" + std::to_string(mission);
  ClientResponse first = Call("GET", target, viewer_);
  const std::string etag = first.Header("ETag");
  EXPECT_EQ(Call("GET", target, viewer_, "", {{"If-None-Match", etag}}).status, 304);
  ASSERT_TRUE(OpenStore()->UpdateMissionStatus(mission, storage::MissionStatus::kCancelled).ok());
  ClientResponse changed = Call("GET", target, viewer_, "", {{"If-None-Match", etag}});
  EXPECT_EQ(changed.status, 200);
  EXPECT_NE(changed.Header("ETag"), etag);
  EXPECT_EQ(Json(changed)["status"], "cancelled");
}

TEST_F(MissionsApiTest, IdempotentPostReturnsTheFirstResponseAndRejectsAChangedBody) {
  const int64_t field = CreateField(PaperFieldJson());
  const std::string body = json{{"field_id", field}, {"order", "paper"}}.dump();
  HeaderList key = {{"Content-Type", "application/json"}, {"Idempotency-Key", "plan-1"}};
  ClientResponse first = Call("POST", "/v1/missions", operator_, body, key);
  ASSERT_EQ(first.status, 201);
  ClientResponse again = Call("POST", "/v1/missions", operator_, body, key);
  EXPECT_EQ(again.status, 201);
  EXPECT_EQ(again.body, first.body);
  EXPECT_EQ(again.Header("Location"), first.Header("Location"));
  ExpectProblem(Call("POST", "/v1/missions", operator_,
                     json{{"field_id", field}, {"order", "ga"}}.dump(), key),
                422, "", "Idempotency-Key");
  EXPECT_EQ(Count("missions"), 1u);
  ExpectProblem(
      Call("POST", "/v1/missions", operator_, body,
           {{"Content-Type", "application/json"}, {"Idempotency-Key", std::string(201, 'k')}}),
      400, "", "Idempotency-Key");
}

TEST_F(MissionsApiTest, TelemetryPagesAndDownsamplesInSeqOrder) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  const SimulationResult run = StoreSimulatedRun(mission);
  const std::string base = "/v1/missions/" + std::to_string(mission) + "/telemetry";
  json page = Json(Call("GET", base + "?limit=100", viewer_));
  ASSERT_EQ(page["samples"].size(), 100u);
  EXPECT_EQ(page["samples"][0]["seq"], 0);
  EXPECT_EQ(page["next_after_seq"], 99);
  EXPECT_NEAR(page["samples"][5]["x_m"].get<double>(), run.samples[5].pose.x_m, 1e-9);
  EXPECT_EQ(page["samples"][5]["path_s_m"].get<double>(), run.samples[5].ref_s_m);
  json next = Json(Call("GET", base + "?limit=100&after_seq=99", viewer_));
  EXPECT_EQ(next["samples"][0]["seq"], 100);
  json sparse = Json(Call("GET", base + "?every=50&limit=100000", viewer_));
  EXPECT_EQ(sparse["samples"].size(), (run.samples.size() + 49) / 50);
  EXPECT_EQ(sparse["samples"][1]["seq"], 50);
  EXPECT_TRUE(sparse["next_after_seq"].is_null());
  ClientResponse csv = Call("GET", base + "?limit=10", viewer_, "", {{"Accept", "text/csv"}});
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 11);
  // A native field has no geo-reference: no lon/lat columns at all.
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')),
            "seq,t_s,x_m,y_m,heading_rad,speed_mps,lateral_error_m,heading_error_rad,segment,"
            "path_s_m");
  ExpectProblem(Call("GET", base + "?limit=0", viewer_), 400, "", "limit");
  ExpectProblem(Call("GET", base + "?every=-2", viewer_), 400, "", "every");
  ExpectProblem(Call("GET", "/v1/missions/999/telemetry", viewer_), 404);
}

TEST_F(MissionsApiTest, TelemetryCsvOfAGeoFieldHasLonLatThatProjectBackToXy) {
  ClientResponse geo = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump(),
                            {{"Content-Type", "application/geo+json"}});
  ASSERT_EQ(geo.status, 201) << geo.body;
  const std::string projection = Json(geo)["projection"];
  const int64_t mission = CreateMission(Json(geo)["id"].get<int64_t>(), {{"swath_width_m", 1.0}});
  const SimulationResult run = StoreSimulatedRun(mission);
  ClientResponse csv =
      Call("GET", "/v1/missions/" + std::to_string(mission) + "/telemetry?limit=100000", viewer_,
           "", {{"Accept", "text/csv"}});
  ASSERT_EQ(csv.status, 200) << csv.body;
  std::istringstream lines(csv.body);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line,
            "seq,t_s,x_m,y_m,heading_rad,speed_mps,lateral_error_m,heading_error_rad,segment,"
            "path_s_m,lon,lat");
  std::size_t rows = 0;
  double worst_m = 0;
  while (std::getline(lines, line)) {
    std::vector<double> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(std::stod(cell));
    ASSERT_EQ(cells.size(), 12u) << line;
    api::ApiResult<Vec2> back = api::ProjectLonLat(projection, cells[10], cells[11]);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    worst_m = std::max(worst_m, std::hypot(back->x() - cells[2], back->y() - cells[3]));
    ++rows;
  }
  EXPECT_EQ(rows, run.samples.size());
  // Rounding to 1e-7 degrees moves a point by at most 0.7 cm here (half a step each way).
  EXPECT_LT(worst_m, 0.01);
}

TEST_F(MissionsApiTest, ReportIsComputedFromTheStoredSamples) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  const SimulationResult run = StoreSimulatedRun(mission);
  ClientResponse response =
      Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_);
  ASSERT_EQ(response.status, 200) << response.body;
  const json report = Json(response);
  EXPECT_EQ(report["sample_count"], run.samples.size());
  EXPECT_EQ(report["path_position_count"], run.samples.size());
  EXPECT_EQ(report["seq"]["missing"], 0);
  EXPECT_EQ(report["seq"]["contiguous"], run.samples.size() - 1);
  const json& metrics = report["metrics"];
  EXPECT_NEAR(metrics["tracked_length_m"].get<double>(), run.tracked_length_m,
              0.01 * run.tracked_length_m);
  EXPECT_NEAR(metrics["run_time_s"].get<double>(), run.run_time_s, 0.1);
  EXPECT_GT(metrics["planned_length_m"].get<double>(), 1000.0);
  // The errors recomputed from the stored poses are the simulator's own.
  ClientResponse read = Call("GET", "/v1/missions/" + std::to_string(mission), viewer_);
  const RunMetrics expected = ComputeMetrics(*api::MissionFromJson(Json(read)), run);
  EXPECT_NEAR(metrics["lateral_straights_m"]["rms"].get<double>(), expected.lateral_straights.rms,
              1e-3);
  EXPECT_NEAR(metrics["lateral_turns_m"]["rms"].get<double>(), expected.lateral_turns.rms, 1e-3);
  EXPECT_NEAR(metrics["lateral_m"]["max"].get<double>(), expected.lateral.max, 1e-3);
  EXPECT_GT(metrics["lateral_turns_m"]["samples"].get<int>(), 0);
}

// The report's clearance is the body swept along the stored poses, measured by the engine
// against the field stored with the mission.
TEST_F(MissionsApiTest, ReportGivesTheTrackedBodysClosestApproach) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  const SimulationResult run = StoreSimulatedRun(mission);
  const json clearance = Json(
      Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_))["clearance"];
  ASSERT_TRUE(clearance.is_object()) << clearance.dump();
  const json document = Json(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_));
  const Mission planned = *api::MissionFromJson(document);
  const Field field = *api::FieldFromJson(document["field"]);
  const BodyClearance expected = MeasureBodyClearance(
      ValidateField(field)->free_space, planned.params.robot.Outline(), BodyPosesOfRun(run));
  EXPECT_NEAR(clearance["min_clearance_m"].get<double>(), expected.min_clearance_m, 1e-9);
  EXPECT_NEAR(clearance["t_s"].get<double>(), expected.t_s, 1e-9);
  EXPECT_NEAR(clearance["at"][0].get<double>(), expected.where.x(), 1e-9);
  EXPECT_NEAR(clearance["at"][1].get<double>(), expected.where.y(), 1e-9);
  EXPECT_EQ(clearance["incursion"], expected.min_clearance_m < 0);
}

// Poses driven straight through the obstacle x 6..9, y 3..9 (heading +x): the report says how
// deep the body went and the area it swept inside (3 m x the body's 0.3 m width).
TEST_F(MissionsApiTest, ReportFlagsABodyDrivenThroughAnObstacle) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  {
    std::unique_ptr<storage::Store> store = OpenStore();
    std::vector<storage::TelemetryRow> rows;
    for (int i = 0; i <= 140; ++i) {
      rows.push_back({mission, i, 0.1 * i, 4 + 0.05 * i, 6, 0, 0.5, 0, 0, 0, std::nullopt});
    }
    furrow::testing::StoreEndedRun(*store, mission, std::move(rows));
  }
  const json clearance = Json(
      Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_))["clearance"];
  ASSERT_TRUE(clearance.is_object()) << clearance.dump();
  EXPECT_TRUE(clearance["incursion"].get<bool>());
  // The deepest body corner: at x = 7.5, 1.5 m from the obstacle's sides.
  EXPECT_NEAR(clearance["min_clearance_m"].get<double>(), -1.5, 1e-9);
  EXPECT_NEAR(clearance["area_outside_m2"].get<double>(), 3 * RobotParams{}.width_m, 1e-4);
}

TEST_F(MissionsApiTest, ReportWithoutSamplesHasNoClearance) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  EXPECT_TRUE(
      Json(Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_))["clearance"]
          .is_null());
}

// Rows stored before robots reported their path position: null in the JSON, an empty last
// column in the CSV, none counted by the report.
TEST_F(MissionsApiTest, SamplesWithoutPathPositionReadBackWithout) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  {
    std::unique_ptr<storage::Store> store = OpenStore();
    furrow::testing::StoreEndedRun(*store, mission,
                                   {{mission, 0, 0, 1, 2, 0, 0.5, 0, 0, 0, std::nullopt}});
  }
  const std::string base = "/v1/missions/" + std::to_string(mission);
  EXPECT_TRUE(Json(Call("GET", base + "/telemetry", viewer_))["samples"][0]["path_s_m"].is_null());
  ClientResponse csv = Call("GET", base + "/telemetry", viewer_, "", {{"Accept", "text/csv"}});
  EXPECT_EQ(csv.body.substr(csv.body.find('\n') + 1), "0,0,1,2,0,0.5,0,0,0,\n");
  EXPECT_EQ(Json(Call("GET", base + "/report", viewer_))["path_position_count"], 0);
}

TEST_F(MissionsApiTest, ReportCountsGapsInSeq) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  StoreSimulatedRun(mission, {10, 11, 12, 500});
  const json report =
      Json(Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_));
  EXPECT_EQ(report["seq"]["missing"], 4);
  EXPECT_EQ(report["seq"]["contiguous"], 9);
}

}  // namespace
}  // namespace furrow::testing
