// The as-seeded map against a real furrowd: the report's "as_seeded" member and
// GET /v1/missions/{id}/as-seeded (GeoJSON, lon/lat on a geo-referenced field) from telemetry
// stored in the daemon's SQLite file, and the answers to bad requests.
#include <algorithm>
#include <cmath>
#include <functional>

#include "api/codec.h"
#include "engine/simulation.h"
#include "engine/tracker.h"
#include "server/api_fixture.h"
#include "server/run_support.h"
#include "storage/store.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

constexpr char kGeoJson[] = "application/geo+json";

class AsSeededApiTest : public ApiTest {
 protected:
  // Simulates the stored mission: the samples that `keep` accepts as telemetry rows, seq
  // numbered from `first_seq` in order (`first_seq` -1: the sample's own index).
  std::vector<storage::TelemetryRow> SimulatedRows(
      int64_t mission_id, const std::function<bool(const SimSample&)>& keep = nullptr,
      int64_t first_seq = -1, Mission* mission_out = nullptr) {
    api::ApiResult<Mission> mission = api::MissionFromJson(
        Json(Call("GET", "/v1/missions/" + std::to_string(mission_id), viewer_)));
    EXPECT_TRUE(mission.ok());
    SimulationConfig config = ConfigForRobot(SimulationConfig{}, mission->params.robot);
    config.controller = *ParseController("tuned-law+ff-pi");
    StatusOr<SimulationResult> run = Simulate(*mission, config);
    EXPECT_TRUE(run.ok()) << run.status().ToString();
    EXPECT_EQ(run->outcome, RunOutcome::kReachedEnd);
    std::vector<storage::TelemetryRow> rows;
    for (std::size_t i = 0; i < run->samples.size(); ++i) {
      const SimSample& s = run->samples[i];
      if (keep && !keep(s)) continue;
      const int64_t seq = first_seq < 0 ? static_cast<int64_t>(i) : first_seq + rows.size();
      rows.push_back({mission_id, seq, s.t_s, s.pose.x_m, s.pose.y_m, s.pose.theta_rad, s.speed_mps,
                      s.lateral_error_m, s.heading_error_rad, s.segment, s.ref_s_m});
    }
    if (mission_out != nullptr) *mission_out = *mission;
    return rows;
  }

  // Simulates the stored mission and stores the samples that `keep` accepts as its telemetry.
  // Returns the mission.
  Mission StoreRun(int64_t mission_id,
                   const std::function<bool(const SimSample&)>& keep = nullptr) {
    Mission mission;
    std::vector<storage::TelemetryRow> rows = SimulatedRows(mission_id, keep, -1, &mission);
    std::unique_ptr<storage::Store> store = OpenStore();
    testing::StoreEndedRun(*store, mission_id, std::move(rows));
    return mission;
  }

  // Stores a run of `mission_id` cancelled where its samples reach `stop_s_m`, and the run
  // that resumes it from `start_s_m`, completed: the two run ids.
  std::pair<int64_t, int64_t> StoreResumedRuns(storage::Store& store, int64_t mission_id,
                                               double stop_s_m, double start_s_m) {
    const int64_t first = testing::StoreEndedRun(
        store, mission_id,
        SimulatedRows(mission_id, [&](const SimSample& s) { return s.ref_s_m <= stop_s_m; }),
        storage::MissionStatus::kCancelled);
    StatusOr<storage::RunRecord> second =
        store.CreateRun(mission_id, storage::RunStart{"r-stored", start_s_m, first});
    EXPECT_TRUE(second.ok()) << second.status().ToString();
    if (!second.ok()) return {first, 0};
    for (storage::MissionStatus to :
         {storage::MissionStatus::kAccepted, storage::MissionStatus::kRunning,
          storage::MissionStatus::kCompleted}) {
      EXPECT_TRUE(store.UpdateRunStatus(second->id, to).ok());
    }
    std::vector<storage::TelemetryRow> rows = SimulatedRows(
        mission_id, [&](const SimSample& s) { return s.ref_s_m >= start_s_m; }, 0);
    for (storage::TelemetryRow& row : rows) row.run_id = second->id;
    store.telemetry_writer().Enqueue(std::move(rows));
    EXPECT_TRUE(store.telemetry_writer().Flush().ok());
    return {first, second->id};
  }

  json Report(int64_t mission) {
    ClientResponse response =
        Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_);
    EXPECT_EQ(response.status, 200) << response.body;
    return Json(response);
  }

  ClientResponse Map(int64_t mission, const std::string& query = "") {
    return Call("GET", "/v1/missions/" + std::to_string(mission) + "/as-seeded" + query, viewer_,
                "", {{"Accept", kGeoJson}});
  }
};

TEST_F(AsSeededApiTest, ReportAndMapOfATrackedRunAgree) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  StoreRun(mission);
  const json summary = Report(mission)["as_seeded"];
  ASSERT_TRUE(summary.is_object()) << summary.dump();
  EXPECT_EQ(summary["tool_width_m"], 0.3);
  // A run tracked within centimetres seeds what its mission meant to: the skips it leaves are
  // slivers, well under 1 % of the ground.
  const double intended_m2 = summary["intended_m2"].get<double>();
  EXPECT_GT(intended_m2, 0.8 * summary["field_free_area_m2"].get<double>());
  EXPECT_NEAR(summary["seeded"]["m2"].get<double>(), intended_m2, 0.02 * intended_m2);
  EXPECT_LT(summary["missed"]["percent_of_field"].get<double>(), 1.0);
  EXPECT_NEAR(summary["seeded"]["ha"].get<double>(), summary["seeded"]["m2"].get<double>() / 1e4,
              1e-4);

  ClientResponse response = Map(mission);
  ASSERT_EQ(response.status, 200) << response.body;
  EXPECT_EQ(response.Header("Content-Type"), kGeoJson);
  const json map = Json(response);
  EXPECT_EQ(map["type"], "FeatureCollection");
  EXPECT_FALSE(map.contains("projection"));  // a native field: local metres
  EXPECT_EQ(map["crs_note"], "local metric frame of the field: x east, y north, metres");
  EXPECT_EQ(map["as_seeded"], summary);
  ASSERT_EQ(map["features"].size(), 3u);
  const char* layers[] = {"seeded", "missed", "seeded_twice"};
  for (std::size_t k = 0; k < 3; ++k) {
    const json& feature = map["features"][k];
    EXPECT_EQ(feature["properties"]["layer"], layers[k]);
    EXPECT_EQ(feature["properties"]["ha"], summary[layers[k]]["ha"]);
    EXPECT_EQ(feature["geometry"]["type"], "MultiPolygon");
  }
  // The seeded ground lies in the 24 m x 15 m field.
  const json& seeded = map["features"][0]["geometry"]["coordinates"];
  ASSERT_FALSE(seeded.empty());
  for (const json& ring : seeded[0]) {
    for (const json& p : ring) {
      EXPECT_GE(p[0].get<double>(), -0.05);
      EXPECT_LE(p[0].get<double>(), 24.05);
      EXPECT_GE(p[1].get<double>(), -0.05);
      EXPECT_LE(p[1].get<double>(), 15.05);
    }
  }
}

TEST_F(AsSeededApiTest, LostStretchOfASwathIsASkip) {
  const int64_t field = CreateField(PaperFieldJson());
  const int64_t full = CreateMission(field);
  const Mission mission = StoreRun(full);
  // The second mission's telemetry lacks 4 m in the middle of its first long swath: nothing
  // shows that the tool worked there.
  const Segment* swath = nullptr;
  for (const Segment& s : mission.segments) {
    if (s.type == SegmentType::kSwath && s.length_m > 8) {
      swath = &s;
      break;
    }
  }
  ASSERT_NE(swath, nullptr);
  const int index = static_cast<int>(swath - mission.segments.data());
  const Vec2 direction = (swath->end - swath->start).normalized();
  const double gap_from_m = swath->length_m / 2 - 2, gap_to_m = swath->length_m / 2 + 2;
  const int64_t lossy = CreateMission(field);
  StoreRun(lossy, [&](const SimSample& s) {
    const double along_m = (s.pose.position() - swath->start).dot(direction);
    return s.segment != index || along_m < gap_from_m || along_m > gap_to_m;
  });
  const json whole = Report(full)["as_seeded"], gap = Report(lossy)["as_seeded"];
  const double tool_m = 0.3;
  const double lost_m2 = gap["missed"]["m2"].get<double>() - whole["missed"]["m2"].get<double>();
  EXPECT_NEAR(lost_m2, (gap_to_m - gap_from_m) * tool_m, 0.25);
  EXPECT_NEAR(whole["seeded"]["m2"].get<double>() - gap["seeded"]["m2"].get<double>(), lost_m2,
              0.05);
  const json& skip = gap["largest_skip"];
  ASSERT_TRUE(skip.is_object()) << gap.dump();
  EXPECT_NEAR(skip["width_m"].get<double>(), tool_m, 0.06);
  const Vec2 place(skip["x_m"].get<double>(), skip["y_m"].get<double>());
  const double along_m = (place - swath->start).dot(direction);
  EXPECT_GT(along_m, gap_from_m - 0.5);
  EXPECT_LT(along_m, gap_to_m + 0.5);
  EXPECT_LT(std::abs((place - swath->start).dot(Vec2(-direction.y(), direction.x()))), tool_m);
}

// A run cancelled part-way and resumed 0.5 m back from where its samples got: the resumed
// run's map covers both runs (as_seeded.runs), so it seeds what one whole run seeds, with the
// overlap seeded twice; the first run's map alone misses what the resumed one drove. Resumed
// 0.8 m ahead instead, the ground between is a skip: no piece joins one run's last pose to the
// next one's first.
TEST_F(AsSeededApiTest, AResumedRunsMapCoversTheRunsItContinues) {
  const int64_t field = CreateField(PaperFieldJson());
  const int64_t whole = CreateMission(field);
  const Mission mission = StoreRun(whole);
  // The middle of a long swath past the first third of the path: the tool is down around it.
  double stop_s_m = 0, segment_start_m = 0;
  for (const Segment& segment : mission.segments) {
    if (segment.type == SegmentType::kSwath && segment.length_m > 8 &&
        segment_start_m > mission.path.back().s_m / 3) {
      stop_s_m = segment_start_m + segment.length_m / 2;
      break;
    }
    segment_start_m += segment.length_m;
  }
  ASSERT_GT(stop_s_m, 0);
  const double overlap_m = 0.5, ahead_m = 0.8;
  const int64_t resumed = CreateMission(field), skipped = CreateMission(field);
  std::unique_ptr<storage::Store> store = OpenStore();
  const auto [first, second] = StoreResumedRuns(*store, resumed, stop_s_m, stop_s_m - overlap_m);
  StoreResumedRuns(*store, skipped, stop_s_m, stop_s_m + ahead_m);

  const json one_run = Report(whole)["as_seeded"];
  const json chained = Report(resumed)["as_seeded"];
  SCOPED_TRACE(one_run.dump() + "\n" + chained.dump());
  EXPECT_EQ(chained["runs"], json::array({first, second}));
  EXPECT_EQ(Json(Map(resumed))["as_seeded"], chained);  // the map route maps the same chain
  EXPECT_NEAR(chained["seeded"]["m2"].get<double>(), one_run["seeded"]["m2"].get<double>(), 0.1);
  EXPECT_NEAR(chained["missed"]["m2"].get<double>(), one_run["missed"]["m2"].get<double>(), 0.1);
  const double tool_m = 0.3;
  EXPECT_NEAR(
      chained["seeded_twice"]["m2"].get<double>() - one_run["seeded_twice"]["m2"].get<double>(),
      overlap_m * tool_m, 0.06);
  const json first_alone = Json(
      Call("GET",
           "/v1/missions/" + std::to_string(resumed) + "/runs/" + std::to_string(first) + "/report",
           viewer_))["as_seeded"];
  EXPECT_EQ(first_alone["runs"], json::array({first}));
  EXPECT_GT(first_alone["missed"]["m2"].get<double>(),
            chained["missed"]["m2"].get<double>() + 0.5 * one_run["seeded"]["m2"].get<double>());

  const json with_skip = Report(skipped)["as_seeded"];
  EXPECT_NEAR(with_skip["missed"]["m2"].get<double>() - one_run["missed"]["m2"].get<double>(),
              ahead_m * tool_m, 0.06)
      << with_skip.dump();
}

TEST_F(AsSeededApiTest, GeoReferencedFieldGivesLonLat) {
  ClientResponse geo = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump(),
                            {{"Content-Type", "application/geo+json"}});
  ASSERT_EQ(geo.status, 201) << geo.body;
  const int64_t mission = CreateMission(Json(geo)["id"].get<int64_t>(), {{"swath_width_m", 1.0}});
  StoreRun(mission);
  const json map = Json(Map(mission));
  EXPECT_EQ(map["projection"], Json(geo)["projection"]);
  EXPECT_EQ(map["crs_note"], "WGS 84 longitude/latitude (RFC 7946)");
  const json& first = map["features"][0]["geometry"]["coordinates"][0][0][0];
  EXPECT_NEAR(first[0].get<double>(), 11.0, 0.001);
  EXPECT_NEAR(first[1].get<double>(), 48.0, 0.001);
  // frame=local: the same map in the field's metres, as the dashboard draws it.
  const json local = Json(Map(mission, "?frame=local"));
  EXPECT_FALSE(local.contains("projection"));
  EXPECT_EQ(local["as_seeded"], map["as_seeded"]);
  const json& p = local["features"][0]["geometry"]["coordinates"][0][0][0];
  EXPECT_GE(p[0].get<double>(), -0.1);
  EXPECT_LE(p[0].get<double>(), 25.1);  // the frame's origin is rounded down to whole metres
  if (map["as_seeded"]["largest_skip"].is_object()) {
    EXPECT_TRUE(map["as_seeded"]["largest_skip"].contains("lon"));
  }
}

TEST_F(AsSeededApiTest, BadRequestsAreProblems) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  // No telemetry: nothing to map (409), and the report says null.
  ExpectProblem(Map(mission), 409, "", "no telemetry");
  EXPECT_TRUE(Report(mission)["as_seeded"].is_null());
  ExpectProblem(Map(999), 404);
  ExpectProblem(Map(mission, "?frame=utm"), 400, "", "frame");
  ExpectProblem(Call("GET", "/v1/missions/" + std::to_string(mission) + "/as-seeded", viewer_, "",
                     {{"Accept", "text/csv"}}),
                406);
  ExpectProblem(Call("GET", "/v1/missions/" + std::to_string(mission) + "/as-seeded", ""), 401);
}

}  // namespace
}  // namespace furrow::testing
