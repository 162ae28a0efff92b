// POST /v1/fields with GeoJSON FeatureCollections against a real furrowd: choosing a polygon
// with ?feature=, MultiPolygon parts, one field per polygon with ?all=true in one transaction,
// errors that point into the collection, nothing stored on a refusal, idempotent replays.
#include "server/api_fixture.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

using FieldImportApiTest = ApiTest;

// GeoFieldFeature() moved east by `offset_m` metres (about), named `name` ("" removes the name).
json Shifted(double offset_m, const std::string& name) {
  json feature = GeoFieldFeature();
  for (json& ring : feature["geometry"]["coordinates"]) {
    for (json& position : ring) position[0] = position[0].get<double>() + offset_m / 74418.0;
  }
  if (name.empty()) {
    feature["properties"].erase("name");
  } else {
    feature["properties"]["name"] = name;
  }
  return feature;
}

json PointFeature() {
  return {{"type", "Feature"},
          {"properties", {{"name", "gate"}}},
          {"geometry", {{"type", "Point"}, {"coordinates", {11.0, 48.0}}}}};
}

json Collection(json features) {
  return {{"type", "FeatureCollection"}, {"features", std::move(features)}};
}

// Two polygons and a point: "north", an unnamed one, and a gate.
json TwoFields() {
  return Collection({Shifted(0, "north"), PointFeature(), Shifted(100, "")});
}

class GeoJsonPost : public FieldImportApiTest {
 protected:
  ClientResponse Post(const json& body, const std::string& query = "", HeaderList headers = {}) {
    headers.emplace_back("Content-Type", "application/geo+json");
    return Call("POST", "/v1/fields" + query, operator_, body.dump(), headers);
  }
};

TEST_F(GeoJsonPost, ACollectionOfOnePolygonMakesThatField) {
  ClientResponse created = Post(Collection({PointFeature(), Shifted(0, "north")}));
  ASSERT_EQ(created.status, 201) << created.body;
  const json field = Json(created);
  EXPECT_EQ(field["name"], "north");
  EXPECT_EQ(field["source"], "geojson");
  EXPECT_EQ(field["geojson"], Shifted(0, "north"));  // the chosen Feature, as posted
  EXPECT_FALSE(field["projection"].get<std::string>().empty());
  EXPECT_EQ(created.Header("Location"), "/v1/fields/" + field["id"].dump());
}

TEST_F(GeoJsonPost, SeveralPolygonsNeedAChoice) {
  ExpectProblem(Post(TwoFields()), 422, "", "?feature=");
  EXPECT_EQ(Count("fields"), 0u);
  ClientResponse by_name = Post(TwoFields(), "?feature=north");
  ASSERT_EQ(by_name.status, 201) << by_name.body;
  EXPECT_EQ(Json(by_name)["geojson"], Shifted(0, "north"));
  ClientResponse by_index = Post(TwoFields(), "?feature=2");
  ASSERT_EQ(by_index.status, 201) << by_index.body;
  EXPECT_EQ(Json(by_index)["geojson"], Shifted(100, ""));
  EXPECT_EQ(Count("fields"), 2u);
}

TEST_F(GeoJsonPost, RefusalsStoreNothing) {
  ExpectProblem(Post(Collection({PointFeature(), PointFeature()})), 422, "",
                "no Polygon feature in the collection (2 features: 2 Point)");
  ExpectProblem(Post(TwoFields(), "?feature=south"), 422, "", "\"north\" (0), 2");
  ExpectProblem(Post(Collection({Shifted(0, "plot"), Shifted(100, "plot")}), "?feature=plot"), 422,
                "", "?feature=0 or ?feature=1");
  ExpectProblem(Post(TwoFields(), "?feature=north&all=true"), 400, "", "cannot be combined");
  ExpectProblem(Post(TwoFields(), "?all=yes"), 400, "", "true or false");
  ExpectProblem(Call("POST", "/v1/fields?feature=1", operator_, PaperFieldJson()), 422, "",
                "native field JSON");
  EXPECT_EQ(Count("fields"), 0u);
}

TEST_F(GeoJsonPost, TheChosenFeaturesErrorsPointIntoTheCollection) {
  json broken = TwoFields();
  broken["features"][2]["geometry"]["coordinates"][0][1][1] = 95.0;
  ExpectProblem(Post(broken, "?feature=2"), 422, "/features/2/geometry/coordinates/0/1/1",
                "latitude");
  // The broken feature does not stand in the way of another.
  EXPECT_EQ(Post(broken, "?feature=north").status, 201);
  json multi = Collection({{{"type", "Feature"},
                            {"properties", {{"name", "split"}}},
                            {"geometry",
                             {{"type", "MultiPolygon"},
                              {"coordinates",
                               {Shifted(0, "")["geometry"]["coordinates"],
                                broken["features"][2]["geometry"]["coordinates"]}}}}}});
  ExpectProblem(Post(multi, "?feature=split.1"), 422, "/features/0/geometry/coordinates/1/0/1/1",
                "latitude");
  EXPECT_EQ(Count("fields"), 1u);
}

TEST_F(GeoJsonPost, MultiPolygonPartsBecomeFieldsOfTheirOwn) {
  const json multi = Collection({{{"type", "Feature"},
                                  {"properties", {{"name", "split"}}},
                                  {"geometry",
                                   {{"type", "MultiPolygon"},
                                    {"coordinates",
                                     {Shifted(0, "")["geometry"]["coordinates"],
                                      Shifted(100, "")["geometry"]["coordinates"]}}}}}});
  ExpectProblem(Post(multi), 422, "", "\"split.0\" (0.0), \"split.1\" (0.1)");
  ClientResponse part = Post(multi, "?feature=0.1");
  ASSERT_EQ(part.status, 201) << part.body;
  const json field = Json(part);
  EXPECT_EQ(field["name"], "split.1");
  EXPECT_EQ(field["geojson"]["geometry"]["type"], "Polygon");
  EXPECT_EQ(field["geojson"]["geometry"]["coordinates"],
            Shifted(100, "")["geometry"]["coordinates"]);
}

TEST_F(GeoJsonPost, AllMakesOneFieldPerPolygonInOneTransaction) {
  ClientResponse created = Post(TwoFields(), "?all=true");
  ASSERT_EQ(created.status, 201) << created.body;
  const json batch = Json(created);
  ASSERT_EQ(batch["fields"].size(), 2u);
  EXPECT_EQ(batch["fields"][0]["name"], "north");
  EXPECT_EQ(batch["fields"][1]["geojson"], Shifted(100, ""));
  EXPECT_EQ(batch["fields"][1]["id"].get<int64_t>(), batch["fields"][0]["id"].get<int64_t>() + 1);
  EXPECT_EQ(Count("fields"), 2u);
  // One bad polygon refuses the whole batch, pointing at it.
  json broken = TwoFields();
  broken["features"][2]["geometry"]["coordinates"][0][1][1] = 95.0;
  ExpectProblem(Post(broken, "?all=true"), 422, "/features/2/geometry/coordinates/0/1/1");
  ExpectProblem(Post(Collection({PointFeature()}), "?all=true"), 422, "", "no Polygon feature");
  EXPECT_EQ(Count("fields"), 2u);
}

TEST_F(GeoJsonPost, IdempotencyKeyReplaysTheChoiceAndTheBatch) {
  const HeaderList key = {{"Idempotency-Key", "import-1"}};
  ClientResponse first = Post(TwoFields(), "?feature=north", key);
  ASSERT_EQ(first.status, 201) << first.body;
  ClientResponse again = Post(TwoFields(), "?feature=north", key);
  EXPECT_EQ(again.body, first.body);
  EXPECT_EQ(again.Header("Idempotent-Replayed"), "true");
  // The same key and body with another choice is another request.
  ExpectProblem(Post(TwoFields(), "?feature=2", key), 422, "", "different request");
  EXPECT_EQ(Count("fields"), 1u);

  const HeaderList batch_key = {{"Idempotency-Key", "import-all"}};
  ClientResponse batch = Post(TwoFields(), "?all=true", batch_key);
  ASSERT_EQ(batch.status, 201) << batch.body;
  ClientResponse replay = Post(TwoFields(), "?all=true", batch_key);
  EXPECT_EQ(replay.status, 201);
  EXPECT_EQ(replay.body, batch.body);
  EXPECT_EQ(replay.Header("Idempotent-Replayed"), "true");
  EXPECT_EQ(Count("fields"), 3u);
}

TEST_F(GeoJsonPost, ALoneFeatureIsReadAsBefore) {
  ClientResponse created = Post(GeoFieldFeature());
  ASSERT_EQ(created.status, 201) << created.body;
  EXPECT_EQ(Json(created)["geojson"], GeoFieldFeature());
  json broken = GeoFieldFeature();
  broken["geometry"]["coordinates"][0][1][1] = 95.0;
  ExpectProblem(Post(broken), 422, "/geometry/coordinates/0/1/1", "latitude");
  ExpectProblem(Post(PointFeature()), 422, "/geometry/type", "Polygon");
  ClientResponse unsupported = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump(),
                                    {{"Content-Type", "text/plain"}});
  ExpectProblem(unsupported, 415, "", "application/geo+json");
  EXPECT_EQ(Count("fields"), 1u);
}

}  // namespace
}  // namespace furrow::testing
