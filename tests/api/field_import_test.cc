// Reading field candidates from GeoJSON Features and FeatureCollections, choosing one by name or
// index, and errors that point into the input.
#include "api/field_import.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace furrow::api {
namespace {

using json = nlohmann::json;

// A closed ring of a square `size_deg` wide with its south-west corner at (lon, lat).
json Ring(double lon, double lat, double size_deg = 0.0003) {
  return json::array({json::array({lon, lat}), json::array({lon + size_deg, lat}),
                      json::array({lon + size_deg, lat + size_deg}),
                      json::array({lon, lat + size_deg}), json::array({lon, lat})});
}

json Feature(json geometry, const std::string& name = "") {
  json properties = json::object();
  if (!name.empty()) properties["name"] = name;
  return {{"type", "Feature"}, {"properties", properties}, {"geometry", std::move(geometry)}};
}

json Polygon(double lon, double lat) {
  return {{"type", "Polygon"}, {"coordinates", json::array({Ring(lon, lat)})}};
}

json Point() {
  return {{"type", "Point"}, {"coordinates", {11.0, 48.0}}};
}

json Line() {
  return {{"type", "LineString"}, {"coordinates", {{11.0, 48.0}, {11.001, 48.0}}}};
}

// A vector, not a json: a one-element braced list would be a copy under some compilers, an
// array under others.
json Collection(std::vector<json> features) {
  return {{"type", "FeatureCollection"}, {"features", json(std::move(features))}};
}

FieldCandidates Read(const json& document) {
  ApiResult<FieldCandidates> found = GeoJsonCandidates(document);
  EXPECT_TRUE(found.ok()) << found.error().ToString();
  return found.ok() ? std::move(found).value() : FieldCandidates{};
}

std::string ChoiceError(const json& document, const std::optional<std::string>& choice) {
  ApiResult<FieldCandidate> chosen = ChooseCandidate(Read(document), choice);
  EXPECT_FALSE(chosen.ok());
  if (chosen.ok()) return "";
  EXPECT_EQ(chosen.error().pointer, "");
  EXPECT_EQ(chosen.error().code, StatusCode::kInvalidArgument);
  return chosen.error().detail;
}

TEST(GeoJsonCandidates, ALoneFeatureIsOneCandidateAsGiven) {
  const json feature = Feature(Polygon(11.0, 48.0), "north");
  const FieldCandidates found = Read(feature);
  ASSERT_EQ(found.candidates.size(), 1u);
  EXPECT_EQ(found.candidates[0].label, "north");
  EXPECT_EQ(found.candidates[0].feature, feature);
  EXPECT_EQ(found.candidates[0].source, "geojson");
  EXPECT_EQ(found.candidates[0].pointer, "");
  ApiResult<FieldCandidate> chosen = ChooseCandidate(found, std::nullopt);
  ASSERT_TRUE(chosen.ok());
  EXPECT_EQ(chosen->feature, feature);
}

TEST(GeoJsonCandidates, ALoneFeatureOfAnotherGeometryKeepsFieldFromGeoJsonsError) {
  ApiResult<FieldCandidates> found = GeoJsonCandidates(Feature(Point()));
  ASSERT_FALSE(found.ok());
  EXPECT_EQ(found.error().pointer, "/geometry/type");
  EXPECT_EQ(found.error().ToString(), FieldFromGeoJson(Feature(Point())).error().ToString());
}

TEST(GeoJsonCandidates, JsonWithoutTypeIsNativeFieldJson) {
  const json native = {{"boundary", {{0, 0}, {10, 0}, {10, 10}}}};
  const FieldCandidates found = Read(native);
  ASSERT_TRUE(found.native);
  EXPECT_EQ(*found.native, native);
  EXPECT_TRUE(found.candidates.empty());
  EXPECT_TRUE(Read(json::array({1, 2})).native);
}

TEST(GeoJsonCandidates, ACollectionsPolygonsAreCandidatesAndTheRestIsCounted) {
  const json collection =
      Collection({Feature(Point()),
                  Feature(Polygon(11.0, 48.0), "north"),
                  Feature(Line()),
                  Feature(Polygon(11.01, 48.0)),
                  Feature(Point()),
                  {{"type", "Feature"}, {"properties", nullptr}, {"geometry", nullptr}}});
  const FieldCandidates found = Read(collection);
  ASSERT_EQ(found.candidates.size(), 2u);
  EXPECT_EQ(found.candidates[0].label, "north");
  EXPECT_EQ(found.candidates[0].index, "1");
  EXPECT_EQ(found.candidates[0].pointer, "/features/1");
  EXPECT_EQ(found.candidates[0].feature, collection["features"][1]);
  EXPECT_EQ(found.candidates[1].label, "3");  // unnamed: its index
  EXPECT_EQ(found.feature_count, 6u);
  EXPECT_EQ(found.skipped,
            (std::map<std::string, int>{{"Point", 2}, {"LineString", 1}, {"no geometry", 1}}));
}

TEST(GeoJsonCandidates, MultiPolygonPartsAreCandidatesOfTheirOwn) {
  const json multi = {
      {"type", "MultiPolygon"},
      {"coordinates", {json::array({Ring(11.0, 48.0)}), json::array({Ring(11.01, 48.0)})}}};
  const FieldCandidates found =
      Read(Collection({Feature(Polygon(11.02, 48.0)), Feature(multi, "east"), Feature(multi)}));
  ASSERT_EQ(found.candidates.size(), 5u);
  EXPECT_EQ(found.candidates[1].label, "east.0");
  EXPECT_EQ(found.candidates[2].label, "east.1");
  EXPECT_EQ(found.candidates[2].index, "1.1");
  EXPECT_EQ(found.candidates[4].label, "2.1");
  // Each part is a Polygon Feature named after its label, with the part's rings.
  const json& part = found.candidates[2].feature;
  EXPECT_EQ(part["geometry"]["type"], "Polygon");
  EXPECT_EQ(part["geometry"]["coordinates"], multi["coordinates"][1]);
  EXPECT_EQ(part["properties"]["name"], "east.1");
  ApiResult<GeoField> field = CandidateField(found.candidates[2]);
  ASSERT_TRUE(field.ok()) << field.error().ToString();
  EXPECT_EQ(field->field.name, "east.1");
}

TEST(GeoJsonCandidates, AOnePartMultiPolygonIsAPlainCandidate) {
  const json multi = {{"type", "MultiPolygon"}, {"coordinates", {json::array({Ring(11.0, 48.0)})}}};
  const FieldCandidates found = Read(Feature(multi, "west"));
  ASSERT_EQ(found.candidates.size(), 1u);
  EXPECT_EQ(found.candidates[0].label, "west");
  EXPECT_EQ(found.candidates[0].feature["geometry"]["type"], "Polygon");
  EXPECT_TRUE(CandidateField(found.candidates[0]).ok());
}

TEST(GeoJsonCandidates, StructuralErrorsPointIntoTheCollection) {
  struct Case {
    json document;
    std::string pointer;
  };
  const Case cases[] = {
      {{{"type", "Polygon"}}, "/type"},
      {{{"type", "FeatureCollection"}}, "/features"},
      {{{"type", "FeatureCollection"}, {"features", "none"}}, "/features"},
      {Collection({Feature(Point()), 5}), "/features/1"},
      {Collection({{{"type", "Polygon"}}}), "/features/0/type"},
      {Collection({{{"type", "Feature"}}}), "/features/0/geometry"},
      {Collection({Feature({{"coordinates", 1}})}), "/features/0/geometry/type"},
      {Collection({Feature({{"type", "MultiPolygon"}, {"coordinates", 3}})}),
       "/features/0/geometry/coordinates"},
  };
  for (const Case& c : cases) {
    ApiResult<FieldCandidates> found = GeoJsonCandidates(c.document);
    ASSERT_FALSE(found.ok()) << c.document.dump();
    EXPECT_EQ(found.error().pointer, c.pointer) << c.document.dump();
  }
}

TEST(ChooseCandidate, NoPolygonSaysWhatTheCollectionHeld) {
  const std::string detail =
      ChoiceError(Collection({Feature(Point()), Feature(Line()), Feature(Point())}), std::nullopt);
  EXPECT_EQ(detail, "no Polygon feature in the collection (3 features: 2 Point, 1 LineString)");
  EXPECT_EQ(ChoiceError(Collection(json::array()), "x"),
            "no Polygon feature in the collection (0 features)");
}

TEST(ChooseCandidate, SeveralPolygonsWithoutAChoiceAreListedWithHowToChoose) {
  const std::string detail = ChoiceError(
      Collection({Feature(Polygon(11.0, 48.0), "north"), Feature(Polygon(11.01, 48.0))}),
      std::nullopt);
  EXPECT_NE(detail.find("2 polygons: \"north\" (0), 1"), std::string::npos) << detail;
  EXPECT_NE(detail.find("?feature="), std::string::npos) << detail;
  EXPECT_NE(detail.find("?all=true"), std::string::npos) << detail;
}

TEST(ChooseCandidate, AChoiceMatchesANameThenAnIndex) {
  const json collection =
      Collection({Feature(Polygon(11.0, 48.0), "north"), Feature(Polygon(11.01, 48.0)),
                  Feature(Polygon(11.02, 48.0), "1")});
  const FieldCandidates found = Read(collection);
  EXPECT_EQ(ChooseCandidate(found, "north")->index, "0");
  EXPECT_EQ(ChooseCandidate(found, "0")->label, "north");  // by index, although named
  EXPECT_EQ(ChooseCandidate(found, "1")->index, "2");      // the name "1" comes first
  const std::string detail = ChoiceError(collection, "south");
  EXPECT_NE(detail.find("\"south\" matches no polygon"), std::string::npos) << detail;
  EXPECT_NE(detail.find("\"north\" (0)"), std::string::npos) << detail;
}

TEST(ChooseCandidate, ASharedNameIsChosenByIndex) {
  const json collection =
      Collection({Feature(Polygon(11.0, 48.0), "plot"), Feature(Point(), "plot"),
                  Feature(Polygon(11.01, 48.0), "plot")});
  const std::string detail = ChoiceError(collection, "plot");
  EXPECT_NE(detail.find("2 polygons are named \"plot\""), std::string::npos) << detail;
  EXPECT_NE(detail.find("?feature=0 or ?feature=2"), std::string::npos) << detail;
  EXPECT_EQ(ChooseCandidate(Read(collection), "2")->pointer, "/features/2");
}

TEST(ChooseCandidate, LongListsAreCut) {
  json features = json::array();
  for (std::size_t i = 0; i < kMaxListedCandidates + 5; ++i) {
    features.push_back(Feature(Polygon(11.0 + 0.001 * static_cast<double>(i), 48.0)));
  }
  const std::string detail = ChoiceError(Collection(features), std::nullopt);
  EXPECT_NE(detail.find(", 19 and 5 more"), std::string::npos) << detail;
  EXPECT_EQ(detail.find(", 20"), std::string::npos) << detail;
}

TEST(CandidateField, ErrorsOfTheChosenFeaturePointIntoTheCollection) {
  json bad_ring = Ring(11.0, 48.0);
  bad_ring[2] = {11.0003, 95.0};  // latitude out of range
  const json polygon = {{"type", "Polygon"}, {"coordinates", {bad_ring}}};
  const json multi = {{"type", "MultiPolygon"},
                      {"coordinates", {json::array({Ring(11.01, 48.0)}), json::array({bad_ring})}}};
  const FieldCandidates found =
      Read(Collection({Feature(Point()), Feature(polygon), Feature(multi, "m")}));
  ASSERT_EQ(found.candidates.size(), 3u);
  EXPECT_EQ(CandidateField(found.candidates[0]).error().pointer,
            "/features/1/geometry/coordinates/0/2/1");
  EXPECT_TRUE(CandidateField(found.candidates[1]).ok());
  EXPECT_EQ(CandidateField(found.candidates[2]).error().pointer,
            "/features/2/geometry/coordinates/1/0/2/1");
  // A lone Feature's errors are FieldFromGeoJson's own.
  const FieldCandidates lone = Read(Feature(polygon));
  EXPECT_EQ(CandidateField(lone.candidates[0]).error().ToString(),
            FieldFromGeoJson(Feature(polygon)).error().ToString());
}

TEST(CandidateField, FormatsThatAreNotJsonNameTheCandidateInTheDetail) {
  json bad_ring = Ring(11.0, 48.0);
  bad_ring[2] = {11.0003, 95.0};
  FieldCandidate candidate{"layer fields, feature 7",
                           Feature({{"type", "Polygon"}, {"coordinates", {bad_ring}}}), "kml"};
  ApiResult<GeoField> field = CandidateField(candidate);
  ASSERT_FALSE(field.ok());
  EXPECT_EQ(field.error().pointer, "");
  EXPECT_EQ(field.error().detail.rfind("layer fields, feature 7: latitude", 0), 0u)
      << field.error().detail;
}

TEST(FieldFormats, JsonMediaTypesReadGeoJson) {
  ASSERT_NE(FindFieldFormat("application/geo+json"), nullptr);
  ASSERT_NE(FindFieldFormat("application/json"), nullptr);
  EXPECT_EQ(FindFieldFormat("text/plain"), nullptr);
  ApiResult<FieldCandidates> found = FindFieldFormat("application/geo+json")
                                         ->read(Collection({Feature(Polygon(11.0, 48.0))}).dump());
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->candidates.size(), 1u);
  ApiResult<FieldCandidates> broken = FindFieldFormat("application/json")->read("{\"type\":");
  ASSERT_FALSE(broken.ok());
  EXPECT_TRUE(IsJsonSyntaxError(broken.error()));
}

}  // namespace
}  // namespace furrow::api
