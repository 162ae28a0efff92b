// The field-file readers in-process (field_import.h): labels and names, the zip limits, memory
// files removed after each call, and calls on many threads at once.
#include <gtest/gtest.h>

#include <thread>

#include "api/field_import.h"
#include "support/field_file_writer.h"

namespace furrow::api {
namespace {

using furrow::testing::IsoxmlLineString;
using furrow::testing::IsoxmlTaskData;
using furrow::testing::TestLayer;
using furrow::testing::TestPolygon;
using furrow::testing::TestRing;
using furrow::testing::WriteOgrFile;
using furrow::testing::WriteOgrFiles;
using furrow::testing::ZipFiles;

// A square of `side_deg` degrees at (lon, lat).
TestPolygon Square(const std::string& name, double lon, double lat, double side_deg = 0.001) {
  return {name,
          {{{lon, lat},
            {lon + side_deg, lat},
            {lon + side_deg, lat + side_deg},
            {lon, lat + side_deg}}}};
}

std::vector<std::string> Labels(const std::vector<FieldCandidate>& candidates) {
  std::vector<std::string> labels;
  for (const FieldCandidate& candidate : candidates) labels.push_back(candidate.label);
  return labels;
}

std::vector<std::string> MemoryFileNames() {
  std::vector<std::string> names;
  char** listed = VSIReadDir("/vsimem/");
  for (char** name = listed; name != nullptr && *name != nullptr; ++name) {
    if (std::string(*name).rfind("furrow-import-", 0) == 0) names.push_back(*name);
  }
  CSLDestroy(listed);
  return names;
}

TEST(FieldFiles, LabelIsTheNameElseTheIndexCountedOverTheLayers) {
  const std::string gpkg =
      WriteOgrFile("GPKG", "farm.gpkg",
                   {{"north", {Square("A", 11.0, 48.0), Square("twin", 11.01, 48.0)}},
                    {"south", {Square("twin", 11.02, 48.0), Square("", 11.03, 48.0)}}});
  ApiResult<FieldCandidates> found = CandidatesFromGeoPackage(gpkg);
  ASSERT_TRUE(found.ok()) << found.error().ToString();
  EXPECT_EQ(Labels(found->candidates), (std::vector<std::string>{"A", "twin", "twin", "3"}));
  EXPECT_EQ(found->candidates[2].index, "2");
  EXPECT_EQ(found->candidates[3].feature["properties"]["name"], "south 3");
  EXPECT_EQ(found->container, "GeoPackage");
  for (const FieldCandidate& candidate : found->candidates) {
    EXPECT_EQ(candidate.source, "geopackage");
  }
  // A shared name is chosen by index.
  EXPECT_EQ(ChooseCandidate(*found, std::string("2"))->feature["geometry"]["coordinates"][0][0][0],
            11.02);
  const ApiResult<FieldCandidate> shared = ChooseCandidate(*found, std::string("twin"));
  ASSERT_FALSE(shared.ok());
  EXPECT_EQ(shared.error().detail,
            "2 polygons are named \"twin\": choose by index, ?feature=1 or ?feature=2");
}

TEST(FieldFiles, MultiGeometryPartsAreCandidatesOfTheirOwn) {
  const std::string kml =
      "<kml xmlns=\"http://www.opengis.net/kml/2.2\"><Document><Placemark><name>farm</name>"
      "<MultiGeometry>"
      "<Polygon><outerBoundaryIs><LinearRing><coordinates>11,48 11.001,48 11.001,48.001 11,48"
      "</coordinates></LinearRing></outerBoundaryIs></Polygon>"
      "<Polygon><outerBoundaryIs><LinearRing><coordinates>11.01,48 11.011,48 11.011,48.001 "
      "11.01,48</coordinates></LinearRing></outerBoundaryIs></Polygon>"
      "<Point><coordinates>11,48</coordinates></Point>"
      "</MultiGeometry></Placemark>"
      "<Placemark><name>gate</name><Point><coordinates>11,48</coordinates></Point></Placemark>"
      "</Document></kml>";
  ApiResult<FieldCandidates> found = CandidatesFromKml(kml);
  ASSERT_TRUE(found.ok()) << found.error().ToString();
  EXPECT_EQ(Labels(found->candidates), (std::vector<std::string>{"farm.0", "farm.1"}));
  EXPECT_EQ(found->candidates[1].index, "0.1");
  EXPECT_EQ(found->feature_count, 2u);
  EXPECT_EQ(found->skipped, (std::map<std::string, int>{{"Point", 1}}));
}

TEST(FieldFiles, PartfieldWithTwoBoundariesGivesTwoCandidatesEachWithItsObstacle) {
  auto square = [](double lon, double lat, double size) {
    return TestRing{{lon, lat}, {lon + size, lat}, {lon + size, lat + size}, {lon, lat + size}};
  };
  const std::string obstacle_in_second =
      "<PLN A=\"6\">" + IsoxmlLineString(square(11.0102, 48.0002, 0.0002), 1) + "</PLN>";
  const std::string xml = IsoxmlTaskData(
      "<PFD A=\"PFD7\" C=\"split\" D=\"1\"><PLN A=\"1\">" +
      IsoxmlLineString(square(11.0, 48, 0.001), 1) + "</PLN>" + obstacle_in_second +
      "<PLN A=\"1\">" + IsoxmlLineString(square(11.01, 48, 0.001), 1) + "</PLN><PLN A=\"2\">" +
      IsoxmlLineString(square(11.02, 48, 0.001), 1) + "</PLN></PFD>");
  ApiResult<FieldCandidates> found = CandidatesFromIsoxml(xml);
  ASSERT_TRUE(found.ok()) << found.error().ToString();
  EXPECT_EQ(Labels(found->candidates), (std::vector<std::string>{"split.0", "split.1"}));
  EXPECT_EQ(found->candidates[1].index, "PFD7.1");
  EXPECT_EQ(found->candidates[0].feature["geometry"]["coordinates"].size(), 1u);
  EXPECT_EQ(found->candidates[1].feature["geometry"]["coordinates"].size(), 2u);  // + obstacle
}

TEST(FieldFiles, ZipExpandingBeyondTheLimitIsRefused) {
  const std::string zip = ZipFiles({{"fields.shp", std::string(kMaxImportExpandedBytes + 1, 0)}});
  EXPECT_LT(zip.size(), 1u << 20);  // zeros deflate well: the body limit alone would not catch it
  ApiResult<FieldCandidates> candidates = CandidatesFromZip(zip);
  ASSERT_FALSE(candidates.ok());
  EXPECT_NE(candidates.error().detail.find("more than the limit of"), std::string::npos)
      << candidates.error().detail;
}

TEST(FieldFiles, ZipEntryLeavingTheArchiveIsRefused) {
  ApiResult<FieldCandidates> candidates = CandidatesFromZip(ZipFiles({{"../fields.shp", "x"}}));
  ASSERT_FALSE(candidates.ok());
  EXPECT_NE(candidates.error().detail.find("leaves the archive"), std::string::npos)
      << candidates.error().detail;
}

TEST(FieldFiles, MemoryFilesAreRemovedAfterEveryCall) {
  std::map<std::string, std::string> shapefile =
      WriteOgrFiles("ESRI Shapefile", "fields.shp", {{"fields", {Square("A", 11, 48)}}});
  EXPECT_TRUE(CandidatesFromZip(ZipFiles(shapefile)).ok());
  EXPECT_FALSE(CandidatesFromZip("not a zip").ok());
  EXPECT_FALSE(CandidatesFromKml("<kml/>").ok());
  EXPECT_FALSE(CandidatesFromGeoPackage("SQLite format 3").ok());
  EXPECT_EQ(MemoryFileNames(), std::vector<std::string>{});
}

TEST(FieldFiles, ReadersRunOnManyThreadsAtOnce) {
  constexpr int kThreads = 8;
  std::vector<std::string> zips, kmls;
  for (int i = 0; i < kThreads; ++i) {
    const std::string name = "field-" + std::to_string(i);
    zips.push_back(ZipFiles(WriteOgrFiles("ESRI Shapefile", "fields.shp",
                                          {{"fields", {Square(name, 11 + 0.01 * i, 48)}}})));
    kmls.push_back(
        WriteOgrFile("KML", "fields.kml", {{"fields", {Square(name, 9, 50 + 0.01 * i)}}}));
  }
  std::vector<std::string> read(2 * kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      for (int round = 0; round < 5; ++round) {
        ApiResult<FieldCandidates> shp = CandidatesFromZip(zips[i]);
        ApiResult<FieldCandidates> kml = CandidatesFromKml(kmls[i]);
        read[2 * i] = shp.ok() ? shp->candidates.at(0).label : shp.error().detail;
        read[2 * i + 1] = kml.ok() ? kml->candidates.at(0).label : kml.error().detail;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int i = 0; i < kThreads; ++i) {
    EXPECT_EQ(read[2 * i], "field-" + std::to_string(i));
    EXPECT_EQ(read[2 * i + 1], "field-" + std::to_string(i));
  }
  EXPECT_EQ(MemoryFileNames(), std::vector<std::string>{});
}

}  // namespace
}  // namespace furrow::api
