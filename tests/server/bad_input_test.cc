// Bad input against a real furrowd: each case gets its status and a problem+json body with the
// pointer to the bad member, the daemon serves the next request, and nothing is half-written.
#include "server/api_fixture.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

struct BadRequest {
  const char* name;
  const char* method;
  const char* target;
  std::string body;
  int status;
  const char* pointer;      // "" when the problem has none
  const char* detail_part;  // a piece of the detail that names the problem
  const char* content_type = "application/json";
};

json Square(double side) {
  return json::array({json::array({0, 0}), json::array({side, 0}), json::array({side, side}),
                      json::array({0, side})});
}

std::string FieldWith(const json& boundary, const json& obstacles = json::array()) {
  return json{{"name", "bad"}, {"boundary", boundary}, {"obstacles", obstacles}}.dump();
}

std::string ManyVertices(int count) {
  json ring = json::array();
  for (int i = 0; i < count; ++i) {
    const double a = 2 * M_PI * i / count;
    ring.push_back({50 * std::cos(a), 50 * std::sin(a)});
  }
  return FieldWith(ring);
}

std::vector<BadRequest> FieldCases() {
  return {
      {"malformed json", "POST", "/v1/fields", R"({"boundary": [[0,0],)", 400, "", "parse"},
      {"not an object", "POST", "/v1/fields", "[1,2]", 422, "", "object"},
      {"boundary wrong type", "POST", "/v1/fields", R"({"boundary": "square"})", 422, "/boundary",
       "array"},
      {"missing boundary", "POST", "/v1/fields", R"({"name": "x"})", 422, "/boundary", "required"},
      {"point of three numbers", "POST", "/v1/fields", R"({"boundary": [[0,0],[1,0,5],[1,1]]})",
       422, "/boundary/1", "[x, y]"},
      {"name wrong type", "POST", "/v1/fields",
       R"({"name": 5, "boundary": [[0,0],[10,0],[10,10]]})", 422, "/name", "string"},
      {"unknown member", "POST", "/v1/fields",
       R"({"boundary": [[0,0],[10,0],[10,10]], "obstacle": []})", 422, "/obstacle", "unknown"},
      {"non-finite number", "POST", "/v1/fields", R"({"boundary": [[0,0],[1e999,0],[10,10]]})", 422,
       "/boundary/1/0", "finite"},
      {"too many vertices", "POST", "/v1/fields", ManyVertices(20001), 422, "", "20001 vertices"},
      {"self-intersecting", "POST", "/v1/fields",
       FieldWith(json::parse("[[0,0],[10,10],[10,0],[0,10]]")), 422, "/boundary", "intersect"},
      {"zero area", "POST", "/v1/fields", FieldWith(json::parse("[[0,0],[5,0],[10,0]]")), 422,
       "/boundary", "area"},
      {"obstacle outside", "POST", "/v1/fields",
       FieldWith(Square(10), json::array({json::parse("[[20,20],[25,20],[25,25],[20,25]]")})), 422,
       "/obstacles/0", "outside"},
      {"geojson wrong geometry", "POST", "/v1/fields",
       R"({"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[11,48]}})",
       422, "/geometry/type", "Polygon"},
      {"wrong content type", "POST", "/v1/fields", FieldWith(Square(10)), 415, "", "Content-Type",
       "text/plain"},
  };
}

std::vector<BadRequest> MissionCases() {
  return {
      {"missing field_id", "POST", "/v1/missions", R"({"order":"ga"})", 422, "/field_id",
       "required"},
      {"field_id wrong type", "POST", "/v1/missions", R"({"field_id":"one"})", 422, "/field_id",
       "integer"},
      {"unknown field", "POST", "/v1/missions", R"({"field_id":4242})", 422, "/field_id",
       "does not exist"},
      {"unknown order", "POST", "/v1/missions", R"({"field_id":1,"order":"fastest"})", 422,
       "/order", "paper"},
      {"zero width", "POST", "/v1/missions", R"({"field_id":1,"swath_width_m":0})", 422,
       "/swath_width_m", "positive"},
      {"negative width", "POST", "/v1/missions", R"({"field_id":1,"robot":{"width_m":-1}})", 422,
       "/robot/width_m", "positive"},
      {"non-finite speed", "POST", "/v1/missions", R"({"field_id":1,"cruise_speed_mps":1e999})",
       422, "/cruise_speed_mps", "finite"},
      {"unknown parameter", "POST", "/v1/missions", R"({"field_id":1,"speed":2})", 422, "/speed",
       "unknown"},
      {"malformed json", "POST", "/v1/missions", "{field_id: 1}", 400, "", "parse"},
      {"unknown mission", "GET", "/v1/missions/4242", "", 404, "", "4242"},
      {"non-numeric id", "GET", "/v1/missions/abc", "", 404, "", "abc"},
      {"unknown field id", "GET", "/v1/fields/4242", "", 404, "", "4242"},
      {"unknown route", "GET", "/v1/tractors", "", 404, "", "no route"},
      {"bad page size", "GET", "/v1/fields?page_size=0", "", 400, "", "page_size"},
      {"bad page token", "GET", "/v1/fields?page_token=xyz", "", 400, "", "page_token"},
  };
}

class BadInputTest : public ApiTest {
 protected:
  void Check(const BadRequest& c) {
    SCOPED_TRACE(c.name);
    ClientResponse response =
        Call(c.method, c.target, operator_, c.body, {{"Content-Type", c.content_type}});
    ExpectProblem(response, c.status, c.pointer, c.detail_part);
  }
};

TEST_F(BadInputTest, FieldsAreRejectedWithPointersAndNothingIsStored) {
  for (const BadRequest& c : FieldCases()) Check(c);
  EXPECT_EQ(Count("fields"), 0u);
}

TEST_F(BadInputTest, MissionRequestsAreRejectedWithPointersAndNothingIsStored) {
  ASSERT_EQ(CreateField(PaperFieldJson()), 1);
  for (const BadRequest& c : MissionCases()) Check(c);
  EXPECT_EQ(Count("missions"), 0u);
  EXPECT_EQ(Count("fields"), 1u);
}

TEST_F(BadInputTest, WrongMethodIs405WithAllow) {
  ClientResponse response = Call("PATCH", "/v1/missions/1", operator_, "{}");
  ExpectProblem(response, 405);
  EXPECT_EQ(response.Header("Allow"), "GET, HEAD");
}

TEST_F(BadInputTest, BodyOverTheLimitIs413) {
  std::string huge = R"({"name":")" + std::string(5 * 1024 * 1024, 'a') + R"(","boundary":[]})";
  ExpectProblem(Call("POST", "/v1/fields", operator_, huge), 413);
  EXPECT_EQ(Count("fields"), 0u);
}

TEST_F(BadInputTest, NonHttpRequestLineIs400AndTheConnectionCloses) {
  HttpClient client = daemon_->Client(5);
  ASSERT_TRUE(client.Connect().ok());
  ASSERT_TRUE(client.SendRaw("HELLO THERE\r\n\r\n").ok());
  StatusOr<ClientResponse> response = client.ReadResponse();
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 400);
  EXPECT_EQ(response->Header("Content-Type"), "application/problem+json");
  EXPECT_TRUE(client.WaitForClose(5));
  ExpectStillServing();
}

TEST_F(BadInputTest, GarbageHeaderIs400AndTheConnectionCloses) {
  HttpClient client = daemon_->Client(5);
  ASSERT_TRUE(client.Connect().ok());
  ASSERT_TRUE(client.SendRaw("GET /healthz HTTP/1.1\r\nHost: x\r\nno colon here\r\n\r\n").ok());
  StatusOr<ClientResponse> response = client.ReadResponse();
  ASSERT_TRUE(response.ok()) << response.status().ToString();
  EXPECT_EQ(response->status, 400);
  EXPECT_TRUE(client.WaitForClose(5));
  ExpectStillServing();
}

}  // namespace
}  // namespace furrow::testing
