// furrowd stores a mission's path as its segments alone and rebuilds the samples on each read:
// this holds only because SamplePath is deterministic and the document keeps the segments
// exactly. Planned fields: the paper's (lines and turn arcs) and the farm field near 11.48 E
// with a 3 m tool (a pond, a pole, headlands and transits).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "api/codec.h"
#include "api/geojson.h"
#include "engine/path.h"
#include "engine/planner.h"

namespace furrow::api {
namespace {

using nlohmann::json;

std::string ReadSource(const std::string& relative) {
  std::ifstream in(std::string(FURROW_SOURCE_DIR) + "/" + relative);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Plans `field`, stores the document without samples as furrowd does (dump and parse), decodes
// it, and checks that every rebuilt sample equals the planned one exactly.
void ExpectRebuiltSamplesEqualPlanned(const Field& field, const PlanParams& params) {
  StatusOr<Mission> planned = Plan(field, params);
  ASSERT_TRUE(planned.ok()) << planned.status().ToString();
  ASSERT_GT(planned->path.size(), 1000u);
  MissionJsonOptions options;
  options.include_path = false;
  options.field = &field;
  const json stored = json::parse(MissionToJson(*planned, options).dump());
  ASSERT_FALSE(stored.contains("path"));
  ApiResult<Mission> read = MissionFromJson(stored);
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  ASSERT_EQ(read->path.size(), planned->path.size());
  for (std::size_t i = 0; i < planned->path.size(); ++i) {
    const PathSample& a = planned->path[i];
    const PathSample& b = read->path[i];
    ASSERT_TRUE(a.position == b.position && a.heading_rad == b.heading_rad &&
                a.curvature_1pm == b.curvature_1pm && a.s_m == b.s_m &&
                a.speed_mps == b.speed_mps && a.segment == b.segment)
        << "sample " << i;
  }
  // And the document with its samples is what it always was.
  EXPECT_EQ(PathPointsToJson(read->path, 0, read->path.size()), MissionToJson(*planned)["path"]);
}

TEST(MissionSamples, RebuiltFromTheStoredSegmentsEqualThePlannedOnesOnThePaperField) {
  ApiResult<Field> field =
      FieldFromJson(json::parse(ReadSource("deploy/examples/paper-field.json")));
  ASSERT_TRUE(field.ok());
  PlanParams params;
  params.order = CellOrderMethod::kPaper;
  ExpectRebuiltSamplesEqualPlanned(*field, params);
}

TEST(MissionSamples, RebuiltFromTheStoredSegmentsEqualThePlannedOnesOnTheFarmField) {
  ApiResult<GeoField> geo =
      FieldFromGeoJson(json::parse(ReadSource("deploy/examples/farm-field.geojson")));
  ASSERT_TRUE(geo.ok()) << geo.error().ToString();
  ApiResult<PlanParams> params =
      PlanParamsFromJson({{"swath_width_m", 3.0}, {"order", "paper"}, {"measure_coverage", false}});
  ASSERT_TRUE(params.ok()) << params.error().ToString();
  ExpectRebuiltSamplesEqualPlanned(geo->field, *params);
}

// The CSV writes its numbers with integer conversions: the digits are printf's, -0 excepted.
TEST(MissionSamples, PathCsvHasPrintfsDigits) {
  ApiResult<Field> field =
      FieldFromJson(json::parse(ReadSource("deploy/examples/paper-field.json")));
  ASSERT_TRUE(field.ok());
  StatusOr<Mission> planned = Plan(*field, PlanParams{});
  ASSERT_TRUE(planned.ok());
  auto fixed = [](double value) {
    const double rounded = std::round(value * 1e4) / 1e4;
    char text[64];
    std::snprintf(text, sizeof text, "%.4f", rounded == 0 ? 0.0 : rounded);
    return std::string(text);
  };
  std::string expected = "i,x_m,y_m,speed_mps,segment_type\n";
  for (std::size_t i = 0; i < planned->path.size(); ++i) {
    const PathSample& s = planned->path[i];
    expected += std::to_string(i) + "," + fixed(s.position.x()) + "," + fixed(s.position.y()) +
                "," + fixed(s.speed_mps) + "," +
                SegmentTypeName(planned->segments[s.segment].type) + "\n";
  }
  EXPECT_EQ(MissionPathCsv(MissionToJson(*planned), ""), expected);
}

TEST(MissionSamples, DecodingWithoutSamplingKeepsSegmentsAndStats) {
  ApiResult<Field> field =
      FieldFromJson(json::parse(ReadSource("deploy/examples/paper-field.json")));
  ASSERT_TRUE(field.ok());
  StatusOr<Mission> planned = Plan(*field, PlanParams{});
  ASSERT_TRUE(planned.ok());
  MissionDecodeOptions segments_only;
  segments_only.sample_path = false;
  const json document = MissionToJson(*planned);
  ApiResult<Mission> read = MissionFromJson(document, segments_only);
  ASSERT_TRUE(read.ok());
  EXPECT_TRUE(read->path.empty());
  EXPECT_EQ(read->segments.size(), planned->segments.size());
  EXPECT_EQ(StatsToJson(read->stats), StatsToJson(planned->stats));
  // Without stats, they are computed from a path sampled for the purpose, then dropped.
  json without_stats = document;
  without_stats.erase("stats");
  ApiResult<Mission> recomputed = MissionFromJson(without_stats, segments_only);
  ASSERT_TRUE(recomputed.ok());
  EXPECT_TRUE(recomputed->path.empty());
  EXPECT_EQ(recomputed->stats.planned_duration_s,
            MissionFromJson(without_stats)->stats.planned_duration_s);
  EXPECT_GT(recomputed->stats.planned_duration_s, 0);
}

}  // namespace
}  // namespace furrow::api
