// The field-file readers in-process (field_import.h): labels and names, the zip limits, memory
// files removed after each call, and calls on many threads at once.
#include <gtest/gtest.h>

#include <thread>

#include "api/field_import.h"
#include "support/field_file_writer.h"

namespace furrow::api {
namespace {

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

TEST(FieldFiles, LabelIsTheUniqueNameElseTheIndexCountedOverTheLayers) {
  const std::string gpkg =
      WriteOgrFile("GPKG", "farm.gpkg",
                   {{"north", {Square("A", 11.0, 48.0), Square("twin", 11.01, 48.0)}},
                    {"south", {Square("twin", 11.02, 48.0), Square("", 11.03, 48.0)}}});
  ApiResult<std::vector<FieldCandidate>> candidates = CandidatesFromGeoPackage(gpkg);
  ASSERT_TRUE(candidates.ok()) << candidates.error().ToString();
  EXPECT_EQ(Labels(*candidates), (std::vector<std::string>{"A", "1", "2", "3"}));
  EXPECT_EQ((*candidates)[1].feature["properties"]["name"], "twin");
  EXPECT_EQ((*candidates)[3].feature["properties"]["name"], "south 3");
  for (const FieldCandidate& candidate : *candidates) EXPECT_EQ(candidate.source, "geopackage");
}

TEST(FieldFiles, ChoiceTakesTheOnlyCandidateOrTheLabelledOne) {
  const std::string gpkg =
      WriteOgrFile("GPKG", "farm.gpkg", {{"f", {Square("A", 11.0, 48.0), Square("B", 11.1, 48)}}});
  ApiResult<std::vector<FieldCandidate>> candidates = CandidatesFromGeoPackage(gpkg);
  ASSERT_TRUE(candidates.ok()) << candidates.error().ToString();
  EXPECT_EQ(ChooseFieldCandidate(*candidates, std::string("B"))->label, "B");
  const ApiResult<FieldCandidate> none = ChooseFieldCandidate(*candidates, std::nullopt);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().detail,
            "the file holds 2 polygons: choose one with ?feature=<label>, one of \"A\", \"B\"");
  EXPECT_EQ(ChooseFieldCandidate({candidates->front()}, std::nullopt)->label, "A");
}

TEST(FieldFiles, ZipExpandingBeyondTheLimitIsRefused) {
  const std::string zip = ZipFiles({{"fields.shp", std::string(kMaxImportExpandedBytes + 1, 0)}});
  EXPECT_LT(zip.size(), 1u << 20);  // zeros deflate well: the body limit alone would not catch it
  ApiResult<std::vector<FieldCandidate>> candidates = CandidatesFromZip(zip);
  ASSERT_FALSE(candidates.ok());
  EXPECT_NE(candidates.error().detail.find("more than the limit of"), std::string::npos)
      << candidates.error().detail;
}

TEST(FieldFiles, ZipEntryLeavingTheArchiveIsRefused) {
  ApiResult<std::vector<FieldCandidate>> candidates =
      CandidatesFromZip(ZipFiles({{"../fields.shp", "x"}}));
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
        ApiResult<std::vector<FieldCandidate>> shp = CandidatesFromZip(zips[i]);
        ApiResult<std::vector<FieldCandidate>> kml = CandidatesFromKml(kmls[i]);
        read[2 * i] = shp.ok() ? shp->front().label : shp.error().detail;
        read[2 * i + 1] = kml.ok() ? kml->front().label : kml.error().detail;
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
