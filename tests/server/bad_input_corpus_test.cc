// A corpus of malformed requests against a real furrowd: broken
// JSON, wrong types, huge numbers, deep nesting, huge strings, bad geometry, wrong GeoJSON
// geometry types, bad queries and headers. Each gets its documented 4xx problem+json, the
// daemon serves the next request, and nothing is stored.
#include "server/api_fixture.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

struct Case {
  std::string name;
  std::string method;
  std::string target;
  std::string body;
  int status;
  std::string content_type = "application/json";
};

std::string Ring(const std::string& points) {
  return R"({"boundary":)" + points + "}";
}

std::string Feature(const std::string& geometry) {
  return R"({"type":"Feature","properties":{},"geometry":)" + geometry + "}";
}

std::vector<Case> Corpus() {
  const std::string square = "[[0,0],[10,0],[10,10],[0,10]]";
  std::vector<Case> cases = {
      // Broken JSON: 400.
      {"empty body", "POST", "/v1/fields", "", 400},
      {"truncated", "POST", "/v1/fields", R"({"boundary":[[0,0],)", 400},
      {"trailing comma", "POST", "/v1/fields", R"({"boundary":[[0,0],[1,0],[1,1]],})", 400},
      {"single quotes", "POST", "/v1/fields", "{'boundary': []}", 400},
      {"NaN literal", "POST", "/v1/fields", R"({"boundary":[[0,0],[NaN,0],[1,1]]})", 400},
      {"Infinity literal", "POST", "/v1/fields", R"({"boundary":[[0,0],[Infinity,0],[1,1]]})", 400},
      {"comment", "POST", "/v1/fields", "/* x */ {}", 400},
      {"two documents", "POST", "/v1/fields", "{} {}", 400},
      {"bad utf-8", "POST", "/v1/fields", "{\"name\":\"\xff\xfe\",\"boundary\":" + square + "}",
       400},
      {"bare string", "POST", "/v1/fields", "\"field\"", 422},
      {"null", "POST", "/v1/fields", "null", 422},
      // Wrong types and members: 422.
      {"boundary number", "POST", "/v1/fields", Ring("5"), 422},
      {"boundary object", "POST", "/v1/fields", Ring(R"({"a":1})"), 422},
      {"point string", "POST", "/v1/fields", Ring(R"([[0,0],["1",0],[1,1]])"), 422},
      {"point short", "POST", "/v1/fields", Ring("[[0,0],[1],[1,1]]"), 422},
      {"point bool", "POST", "/v1/fields", Ring("[[0,0],[true,false],[1,1]]"), 422},
      {"obstacles object", "POST", "/v1/fields",
       R"({"boundary":)" + square + R"(,"obstacles":{"a":1}})", 422},
      {"name array", "POST", "/v1/fields", R"({"name":[],"boundary":)" + square + "}", 422},
      {"unknown member", "POST", "/v1/fields", R"({"boundry":)" + square + "}", 422},
      // Huge numbers, deep nesting, huge strings.
      {"overflowing number", "POST", "/v1/fields", Ring("[[0,0],[1e400,0],[1,1]]"), 422},
      {"huge coordinate", "POST", "/v1/fields", Ring("[[0,0],[1e300,0],[1e300,1e300]]"), 422},
      {"deep arrays", "POST", "/v1/fields", std::string(100000, '[') + std::string(100000, ']'),
       422},
      {"deep objects", "POST", "/v1/missions",
       [] {
         std::string text;
         for (int i = 0; i < 50000; ++i) text += R"({"a":)";
         return text + "1" + std::string(50000, '}');
       }(),
       422},
      {"3 MB name", "POST", "/v1/fields",
       json{{"name", std::string(3 << 20, 'x')}, {"boundary", json::parse(square)}}.dump(), 422},
      // Over --max-body-bytes (4 MiB by default): refused before it is read whole.
      {"10 MB name", "POST", "/v1/fields",
       json{{"name", std::string(10 << 20, 'x')}, {"boundary", json::parse(square)}}.dump(), 413},
      // Unicode in names: JSON escapes that are no character, raw control characters.
      {"lone surrogate in name", "POST", "/v1/fields",
       R"({"name":"\ud800","boundary":)" + square + "}", 400},
      {"reversed surrogates in name", "POST", "/v1/fields",
       R"({"name":"\udc00\ud800","boundary":)" + square + "}", 400},
      {"control character in name", "POST", "/v1/fields",
       "{\"name\":\"a\x01"
       "b\",\"boundary\":" +
           square + "}",
       400},
      {"overlong utf-8 in name", "POST", "/v1/fields",
       "{\"name\":\"\xc0\xaf\",\"boundary\":" + square + "}", 400},
      // Geometry.
      {"two points", "POST", "/v1/fields", Ring("[[0,0],[1,0]]"), 422},
      {"duplicate vertices", "POST", "/v1/fields", Ring("[[0,0],[0,0],[0,0],[0,0]]"), 422},
      {"self-intersection", "POST", "/v1/fields", Ring("[[0,0],[10,10],[10,0],[0,10]]"), 422},
      {"collinear", "POST", "/v1/fields", Ring("[[0,0],[5,5],[10,10]]"), 422},
      {"obstacle outside", "POST", "/v1/fields",
       R"({"boundary":)" + square + R"(,"obstacles":[[[20,20],[21,20],[21,21]]]})", 422},
      {"obstacle crossing the boundary", "POST", "/v1/fields",
       R"({"boundary":)" + square + R"(,"obstacles":[[[8,8],[12,8],[12,12],[8,12]]]})", 422},
      {"obstacle on the boundary", "POST", "/v1/fields",
       R"({"boundary":)" + square + R"(,"obstacles":[[[0,2],[0,4],[-1,3]]]})", 422},
      {"obstacle covering everything", "POST", "/v1/fields",
       R"({"boundary":)" + square + R"(,"obstacles":[[[-1,-1],[11,-1],[11,11],[-1,11]]]})", 422},
      // GeoJSON.
      {"geojson point", "POST", "/v1/fields", Feature(R"({"type":"Point","coordinates":[11,48]})"),
       422},
      {"geojson linestring", "POST", "/v1/fields",
       Feature(R"({"type":"LineString","coordinates":[[11,48],[11.1,48]]})"), 422},
      {"geojson multipolygon", "POST", "/v1/fields",
       Feature(R"({"type":"MultiPolygon","coordinates":[]})"), 422},
      {"geojson bare polygon", "POST", "/v1/fields",
       R"({"type":"Polygon","coordinates":[[[11,48],[11.001,48],[11.001,48.001],[11,48]]]})", 422},
      {"geojson ring not closed", "POST", "/v1/fields",
       Feature(
           R"({"type":"Polygon","coordinates":[[[11,48],[11.001,48],[11.001,48.001],[11,48.001]]]})"),
       422},
      {"geojson latitude out of range", "POST", "/v1/fields",
       Feature(
           R"({"type":"Polygon","coordinates":[[[11,95],[11.001,95],[11.001,95.001],[11,95]]]})"),
       422},
      {"geojson polar", "POST", "/v1/fields",
       Feature(
           R"({"type":"Polygon","coordinates":[[[11,86],[11.001,86],[11.001,86.001],[11,86]]]})"),
       422},
      {"geojson no geometry", "POST", "/v1/fields", R"({"type":"Feature","properties":{}})", 422},
      {"geojson feature collection", "POST", "/v1/fields",
       R"({"type":"FeatureCollection","features":[]})", 422, "application/geo+json"},
      // Missions.
      {"mission for no field", "POST", "/v1/missions", R"({"field_id":0})", 422},
      {"negative seed", "POST", "/v1/missions", R"({"field_id":1,"seed":-1})", 422},
      {"fractional seed", "POST", "/v1/missions", R"({"field_id":1,"seed":1.5})", 422},
      {"angle string", "POST", "/v1/missions", R"({"field_id":1,"sweep_angle_deg":"north"})", 422},
      {"huge population", "POST", "/v1/missions", R"({"field_id":1,"ga_population":1e12})", 422},
      {"sample step too small", "POST", "/v1/missions", R"({"field_id":1,"sample_step_m":0.00001})",
       422},
      {"robot not an object", "POST", "/v1/missions", R"({"field_id":1,"robot":7})", 422},
      {"contradicting shorthands", "POST", "/v1/missions",
       R"({"field_id":1,"robot":{"width_m":0.3},"robot_width_m":0.5})", 422},
      // Media types, ids, queries.
      {"text/plain", "POST", "/v1/fields", Ring(square), 415, "text/plain"},
      {"form", "POST", "/v1/missions", "field_id=1", 415, "application/x-www-form-urlencoded"},
      {"octet-stream", "POST", "/v1/fields", Ring(square), 415, "application/octet-stream"},
      {"negative id", "GET", "/v1/fields/-3", "", 404},
      {"huge id", "GET", "/v1/missions/99999999999999999999999", "", 404},
      {"unicode id", "GET", "/v1/fields/%C3%A9", "", 404},
      {"bad percent", "GET", "/v1/fields?page_size=%zz", "", 400},
      {"page size too big", "GET", "/v1/fields?page_size=100000", "", 400},
      {"forged page token", "GET", "/v1/missions?page_token=after:-5", "", 400},
      {"telemetry limit text", "GET", "/v1/missions/1/telemetry?limit=many", "", 400},
  };
  return cases;
}

using BadInputCorpusTest = ApiTest;

TEST_F(BadInputCorpusTest, EveryCaseGetsItsProblemAndTheDaemonKeepsServing) {
  ASSERT_EQ(CreateField(PaperFieldJson()), 1);
  const std::vector<Case> corpus = Corpus();
  ASSERT_GE(corpus.size(), 50u);
  for (const Case& c : corpus) {
    SCOPED_TRACE(c.name);
    HeaderList headers;
    if (!c.content_type.empty()) headers.emplace_back("Content-Type", c.content_type);
    ClientResponse response = Call(c.method, c.target, operator_, c.body, headers);
    ExpectProblem(response, c.status);
  }
  EXPECT_EQ(Count("fields"), 1u);
  EXPECT_EQ(Count("missions"), 0u);
}

// Valid JSON that means something else than it says: each is a 422 naming the member, on every
// route that decodes JSON, and nothing is stored.
TEST_F(BadInputCorpusTest, ValidJsonThatIsWrongIsRefusedAtItsMember) {
  ASSERT_EQ(CreateField(PaperFieldJson()), 1);
  const std::string square = "[[0,0],[10,0],[10,10],[0,10]]";
  const std::string farm = ReadSourceFile("deploy/examples/farm-field.geojson");
  json swapped_beyond_90 = json::parse(farm);
  for (json& ring : swapped_beyond_90["geometry"]["coordinates"]) {
    for (json& position : ring) position = {position[1], position[0].get<double>() + 80};
  }
  json antimeridian = json::parse(farm);
  antimeridian["geometry"]["coordinates"] =
      json::parse("[[[179.9995,-17],[-179.9995,-17],[-179.9995,-16.9995],[179.9995,-17]]]");
  struct Wrong {
    std::string name, target, body, pointer, detail_part;
    const std::string* token;
  };
  const std::vector<Wrong> cases = {
      {"duplicate field name", "/v1/fields",
       R"({"name":"a","boundary":)" + square + R"(,"name":"b"})", "/name", "duplicate key",
       &operator_},
      {"duplicate geojson property", "/v1/fields",
       R"({"type":"Feature","properties":{"name":"a","name":"b"},"geometry":null})",
       "/properties/name", "duplicate key", &operator_},
      {"duplicate mission parameter", "/v1/missions",
       R"({"field_id":1,"robot":{"width_m":0.3,"width_m":0.5}})", "/robot/width_m", "duplicate key",
       &operator_},
      {"duplicate token role", "/v1/tokens", R"({"role":"viewer","role":"admin"})", "/role",
       "duplicate key", &admin_},
      {"latitude beyond 90", "/v1/fields", swapped_beyond_90.dump(), "/geometry/coordinates/0/0/1",
       "[longitude, latitude]", &operator_},
      {"across the antimeridian", "/v1/fields", antimeridian.dump(), "/geometry/coordinates/0/1",
       "antimeridian", &operator_},
      {"cruise speed 1e-300", "/v1/missions", R"({"field_id":1,"cruise_speed_mps":1e-300})",
       "/cruise_speed_mps", "m/s", &operator_},
      {"max speed of a car", "/v1/missions",
       R"({"field_id":1,"robot":{"max_speed_mps":50,"cruise_speed_mps":20}})",
       "/robot/max_speed_mps", "m/s", &operator_},
  };
  for (const Wrong& c : cases) {
    SCOPED_TRACE(c.name);
    ExpectProblem(Call("POST", c.target, *c.token, c.body), 422, c.pointer, c.detail_part);
  }
  EXPECT_EQ(Count("fields"), 1u);
  EXPECT_EQ(Count("missions"), 0u);
}

// The farm field written [lat, lon] is a valid field in the Arabian Sea: it is stored, and the
// field says, on creation and on every read, that its boundary runs the wrong way round.
TEST_F(BadInputCorpusTest, SwappedLonLatFieldIsAcceptedWithAWarning) {
  json farm = json::parse(ReadSourceFile("deploy/examples/farm-field.geojson"));
  const json as_exported = Json(Call("POST", "/v1/fields", operator_, farm.dump()));
  EXPECT_FALSE(as_exported.contains("warnings")) << as_exported.dump();
  for (json& ring : farm["geometry"]["coordinates"]) {
    for (json& position : ring) std::swap(position[0], position[1]);
  }
  ClientResponse created = Call("POST", "/v1/fields", operator_, farm.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  for (const json& resource :
       {Json(created), Json(Call("GET", created.Header("Location"), viewer_))}) {
    ASSERT_EQ(resource["warnings"].size(), 1u) << resource.dump();
    EXPECT_EQ(resource["warnings"][0]["pointer"], "/geometry/coordinates/0");
    EXPECT_NE(resource["warnings"][0]["detail"].get<std::string>().find("UTM zone 39N"),
              std::string::npos);
  }
}

// The other side of the unicode cases: a well-formed name in any script is kept byte for byte.
TEST_F(BadInputCorpusTest, UnicodeNamesAreKeptExactly) {
  const std::string name = "Feld S\u00fcd \u7530 \U0001F33E";
  json field = json::parse(PaperFieldJson());
  field["name"] = name;
  ClientResponse created =
      Call("POST", "/v1/fields", operator_, field.dump(), {{"Content-Type", "application/json"}});
  ASSERT_EQ(created.status, 201) << created.body;
  const std::string id = std::to_string(json::parse(created.body).at("id").get<int64_t>());
  ClientResponse fetched = Call("GET", "/v1/fields/" + id, viewer_);
  ASSERT_EQ(fetched.status, 200);
  EXPECT_EQ(json::parse(fetched.body).at("name").get<std::string>(), name);
}

}  // namespace
}  // namespace furrow::testing
