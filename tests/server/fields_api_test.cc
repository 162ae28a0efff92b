// /v1/fields against a real furrowd: create (native and GeoJSON), list with pagination, read
// with ETags, delete (and 409 while a mission on the field is active).
#include <set>

#include "server/api_fixture.h"
#include "storage/store.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

using FieldsApiTest = ApiTest;

TEST_F(FieldsApiTest, CreateNativeFieldAnswers201WithLocationAndTheStoredField) {
  ClientResponse created = Call("POST", "/v1/fields", operator_, PaperFieldJson());
  ASSERT_EQ(created.status, 201) << created.body;
  EXPECT_EQ(created.Header("Content-Type"), "application/json");
  const json field = Json(created);
  const int64_t id = field["id"].get<int64_t>();
  EXPECT_EQ(created.Header("Location"), "/v1/fields/" + std::to_string(id));
  EXPECT_EQ(field["name"], "paper-field");
  EXPECT_EQ(field["source"], "native");
  EXPECT_EQ(field["field"]["boundary"].size(), 4u);
  EXPECT_EQ(field["field"]["obstacles"].size(), 3u);
  EXPECT_NEAR(field["area_m2"].get<double>(), 297.0, 1e-9);
  EXPECT_FALSE(created.Header("ETag").empty());

  ClientResponse read = Call("GET", created.Header("Location"), viewer_);
  ASSERT_EQ(read.status, 200);
  EXPECT_EQ(read.body, created.body);
  EXPECT_EQ(read.Header("ETag"), created.Header("ETag"));
}

TEST_F(FieldsApiTest, GeoJsonFieldIsProjectedToLocalMetres) {
  ClientResponse created = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump(),
                                {{"Content-Type", "application/geo+json"}});
  ASSERT_EQ(created.status, 201) << created.body;
  const json field = Json(created);
  EXPECT_EQ(field["source"], "geojson");
  EXPECT_EQ(field["name"], "geo-field");
  EXPECT_FALSE(field["projection"].get<std::string>().empty());
  EXPECT_EQ(field["geojson"], GeoFieldFeature());
  // 24 m x 15 m minus a 3.6 m x 6 m obstacle, within the degree conversion's accuracy.
  EXPECT_NEAR(field["area_m2"].get<double>(), 24.0 * 15.0 - 3.6 * 6.0, 1.5);
  // Both media types are accepted for a Feature.
  ClientResponse as_json = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump());
  EXPECT_EQ(as_json.status, 201) << as_json.body;
}

TEST_F(FieldsApiTest, ListPagesThroughEveryFieldOnce) {
  std::set<int64_t> created;
  for (int i = 0; i < 5; ++i) created.insert(CreateField(PaperFieldJson()));
  std::set<int64_t> seen;
  std::string target = "/v1/fields?page_size=2";
  int pages = 0;
  while (true) {
    ClientResponse page = Call("GET", target, viewer_);
    ASSERT_EQ(page.status, 200) << page.body;
    const json body = Json(page);
    EXPECT_LE(body["fields"].size(), 2u);
    for (const json& field : body["fields"]) {
      EXPECT_TRUE(seen.insert(field["id"].get<int64_t>()).second) << "listed twice";
      EXPECT_FALSE(field.contains("geojson"));
    }
    ++pages;
    ASSERT_LT(pages, 10);
    if (body["next_page_token"].is_null()) break;
    target = "/v1/fields?page_size=2&page_token=" + body["next_page_token"].get<std::string>();
  }
  EXPECT_EQ(seen, created);
  EXPECT_EQ(pages, 3);
}

TEST_F(FieldsApiTest, ConditionalGetAnswers304ForTheCurrentETag) {
  const int64_t id = CreateField(PaperFieldJson());
  const std::string target = "/v1/fields/" + std::to_string(id);
  ClientResponse first = Call("GET", target, viewer_);
  const std::string etag = first.Header("ETag");
  ASSERT_FALSE(etag.empty());
  ClientResponse again = Call("GET", target, viewer_, "", {{"If-None-Match", etag}});
  EXPECT_EQ(again.status, 304);
  EXPECT_TRUE(again.body.empty());
  EXPECT_EQ(again.Header("ETag"), etag);
  ClientResponse other = Call("GET", target, viewer_, "", {{"If-None-Match", "\"stale\""}});
  EXPECT_EQ(other.status, 200);
}

TEST_F(FieldsApiTest, DeleteRemovesTheFieldAndItsMissions) {
  const int64_t id = CreateField(PaperFieldJson());
  const int64_t mission = CreateMission(id);
  const std::string target = "/v1/fields/" + std::to_string(id);
  ClientResponse deleted = Call("DELETE", target, operator_);
  EXPECT_EQ(deleted.status, 204) << deleted.body;
  ExpectProblem(Call("GET", target, viewer_), 404);
  ExpectProblem(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_), 404);
  ExpectProblem(Call("DELETE", target, operator_), 404);
}

TEST_F(FieldsApiTest, DeleteWhileAMissionIsActiveIs409AndKeepsEverything) {
  const int64_t id = CreateField(PaperFieldJson());
  const int64_t mission = CreateMission(id);
  {
    // Dispatch arrives with the fleet link; set the state through the storage library.
    StatusOr<std::unique_ptr<storage::Store>> store =
        storage::Store::Open({daemon_->database_path()});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    ASSERT_TRUE(
        (*store)->UpdateMissionStatus(mission, storage::MissionStatus::kDispatched, "r1").ok());
  }
  ExpectProblem(Call("DELETE", "/v1/fields/" + std::to_string(id), operator_), 409, "", "active");
  EXPECT_EQ(Call("GET", "/v1/fields/" + std::to_string(id), viewer_).status, 200);
  EXPECT_EQ(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_).status, 200);
}

TEST_F(FieldsApiTest, IdempotencyKeyReplaysTheFirstCreation) {
  HeaderList key = {{"Content-Type", "application/json"}, {"Idempotency-Key", "field-abc"}};
  ClientResponse first = Call("POST", "/v1/fields", operator_, PaperFieldJson(), key);
  ASSERT_EQ(first.status, 201);
  ClientResponse second = Call("POST", "/v1/fields", operator_, PaperFieldJson(), key);
  EXPECT_EQ(second.status, 201);
  EXPECT_EQ(second.body, first.body);
  EXPECT_EQ(second.Header("Location"), first.Header("Location"));
  EXPECT_EQ(second.Header("Idempotent-Replayed"), "true");
  EXPECT_EQ(Count("fields"), 1u);
  json other = json::parse(PaperFieldJson());
  other["name"] = "another";
  ExpectProblem(Call("POST", "/v1/fields", operator_, other.dump(), key), 422, "",
                "different request body");
  EXPECT_EQ(Count("fields"), 1u);
}

}  // namespace
}  // namespace furrow::testing
