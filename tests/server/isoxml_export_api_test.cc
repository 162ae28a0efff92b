// GET /v1/missions/{id}/isoxml against a real furrowd: the farm field's mission as TASKDATA, read
// back by an independent ISOXML parser (the npm isoxml package, tests/formats/check_taskdata.mjs),
// the bare TASKDATA.XML on request, and the problems for missions it cannot export.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <string>

#include "server/api_fixture.h"
#include "support/child_process.h"

#ifndef FURROW_NODE
#error "the build must define FURROW_NODE and FURROW_FORMATS_DIR (tests/CMakeLists.txt)"
#endif

namespace furrow::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string kFormatsDir = FURROW_FORMATS_DIR;

class IsoxmlExportApiTest : public ApiTest {
 protected:
  // The farm field (deploy/examples/farm-field.geojson: a pond and a mast) and a mission on it
  // at a seeder's 3 m spacing (some 90 rows; the default 0.3 m would take tens of seconds).
  void PlanFarmField() {
    farm_ = json::parse(ReadSourceFile("deploy/examples/farm-field.geojson"));
    ClientResponse field = Call("POST", "/v1/fields", operator_, farm_.dump(),
                                {{"Content-Type", "application/geo+json"}});
    ASSERT_EQ(field.status, 201) << field.body;
    mission_ = CreateMission(Json(field)["id"].get<int64_t>(),
                             {{"swath_width_m", 3.0}, {"measure_coverage", false}});
    target_ = "/v1/missions/" + std::to_string(mission_) + "/isoxml";
  }

  // What the export must hold, from the posted Feature and the mission's own document.
  json Expected() {
    const json document = Json(Call("GET", "/v1/missions/" + std::to_string(mission_), viewer_));
    std::size_t rows = 0;
    std::set<int> cells;
    for (const json& s : document["segments"]) {
      if (s["type"] != "swath") continue;
      ++rows;
      cells.insert(s["cell"].get<int>());
    }
    const json& rings = farm_["geometry"]["coordinates"];
    return {{"partfield", farm_["properties"]["name"]},
            {"boundary", rings[0]},
            {"obstacles", rings.size() - 1},
            {"guidance_groups", cells.size()},
            {"guidance_patterns", rows},
            // The posted positions went through the local frame and back: well under 1 mm.
            {"tolerance_deg", 1e-8}};
  }

  json farm_;
  int64_t mission_ = 0;
  std::string target_;
};

fs::path WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  return path;
}

TEST_F(IsoxmlExportApiTest, FarmFieldTaskDataLoadsInTheIsoxmlParser) {
  const std::string node = FURROW_NODE;
  if (node.empty() || node.find("NOTFOUND") != std::string::npos ||
      !fs::exists(kFormatsDir + "/node_modules/isoxml")) {
    GTEST_SKIP() << "needs node and `npm ci --prefix tests/formats` (the isoxml package)";
  }
  PlanFarmField();
  ClientResponse zip = Call("GET", target_, viewer_);
  ASSERT_EQ(zip.status, 200) << zip.body.substr(0, 300);
  EXPECT_EQ(zip.Header("Content-Type"), "application/zip");
  EXPECT_EQ(zip.Header("Content-Disposition"),
            "attachment; filename=\"mission-" + std::to_string(mission_) + "-taskdata.zip\"");
  ASSERT_EQ(zip.body.rfind("PK\x03\x04", 0), 0u) << "a zip archive";

  const fs::path dir = fs::path(daemon_->data_dir()) / "isoxml-check";
  fs::create_directories(dir);
  const fs::path archive = WriteFile(dir / "taskdata.zip", zip.body);
  const json expected = Expected();
  ASSERT_EQ(expected["obstacles"], 2) << "the pond and the mast";
  ASSERT_GT(expected["guidance_patterns"].get<int>(), 50);
  const fs::path expected_file = WriteFile(dir / "expected.json", expected.dump());
  CommandResult checked = RunCommand(
      node, {kFormatsDir + "/check_taskdata.mjs", archive.string(), expected_file.string()});
  EXPECT_EQ(checked.exit_code, 0) << checked.stderr_text << checked.stdout_text;
  const json summary = json::parse(checked.stdout_text, nullptr, false);
  ASSERT_TRUE(summary.is_object()) << checked.stdout_text;
  EXPECT_EQ(summary["obstacles"], expected["obstacles"]);
  EXPECT_EQ(summary["guidance_patterns"], expected["guidance_patterns"]);
  std::cout << "farm field TASKDATA: " << zip.body.size() << " bytes zipped, "
            << checked.stdout_text;
}

TEST_F(IsoxmlExportApiTest, BareTaskDataXmlOnRequestWithItsOwnETag) {
  ClientResponse field = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump());
  ASSERT_EQ(field.status, 201) << field.body;
  target_ =
      "/v1/missions/" + std::to_string(CreateMission(Json(field)["id"].get<int64_t>())) + "/isoxml";
  ClientResponse xml = Call("GET", target_, viewer_, "", {{"Accept", "application/xml"}});
  ASSERT_EQ(xml.status, 200) << xml.body.substr(0, 300);
  EXPECT_EQ(xml.Header("Content-Type"), "application/xml; charset=utf-8");
  EXPECT_EQ(xml.body.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ISO11783_TaskData", 0),
            0u);
  EXPECT_NE(xml.body.find("<PFD A=\"PFD1\" C=\"geo-field\""), std::string::npos);
  EXPECT_NE(xml.body.find("<PLN A=\"6\" B=\"obstacle 1\">"), std::string::npos);
  EXPECT_NE(xml.body.find("<GGP A=\"GGP1\""), std::string::npos);
  EXPECT_NE(xml.body.find("<GPN A=\"GPN1\""), std::string::npos);

  ClientResponse zip = Call("GET", target_, viewer_);
  ASSERT_EQ(zip.status, 200);
  EXPECT_NE(zip.Header("ETag"), xml.Header("ETag"));
  EXPECT_EQ(Call("GET", target_, viewer_, "",
                 {{"Accept", "application/xml"}, {"If-None-Match", xml.Header("ETag")}})
                .status,
            304);
  // The same mission exports the same bytes.
  EXPECT_EQ(Call("GET", target_, viewer_).body, zip.body);
  ExpectProblem(Call("GET", target_, viewer_, "", {{"Accept", "text/csv"}}), 406, "",
                "application/zip");
}

TEST_F(IsoxmlExportApiTest, ANativeFieldHasNoGeoReferenceToExport) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  const std::string target = "/v1/missions/" + std::to_string(mission) + "/isoxml";
  ExpectProblem(Call("GET", target, viewer_), 409, "", "without a geo-reference");
  ExpectProblem(Call("GET", target, viewer_, "", {{"Accept", "application/xml"}}), 409, "",
                "post the field as a GeoJSON Feature");
}

TEST_F(IsoxmlExportApiTest, UnknownMissionsAreNotFound) {
  ExpectProblem(Call("GET", "/v1/missions/999/isoxml", viewer_), 404);
  ExpectProblem(Call("GET", "/v1/missions/abc/isoxml", viewer_), 404);
  EXPECT_EQ(Call("GET", "/v1/missions/999/isoxml", "").status, 401);
}

}  // namespace
}  // namespace furrow::testing
