// Problem types furrowd owns: every `type` a problem can carry is a page furrowd serves, open
// to everyone (/docs/problems/<slug>), or about:blank; the pages come from one table.
#include <set>

#include "server/api_fixture.h"

namespace furrow::testing {
namespace {

using nlohmann::json;
using ProblemTypesApiTest = ApiTest;

TEST_F(ProblemTypesApiTest, EveryTypeAProblemCanCarryResolvesWithoutACredential) {
  std::set<std::string> types;
  for (int status = 400; status <= 599; ++status) {
    types.insert(json::parse(api::ProblemResponse(status, "x", "/").body)["type"]);
  }
  types.erase("about:blank");
  EXPECT_EQ(types.size(), api::ProblemTypes().size());
  for (const std::string& type : types) {
    ClientResponse page = Call("GET", type, "");
    EXPECT_EQ(page.status, 200) << type;
    EXPECT_EQ(page.Header("Content-Type"), "text/html; charset=utf-8") << type;
  }
  // Each page states its status and reason phrase; the index links them all.
  const std::string index = Call("GET", "/docs/problems", "").body;
  for (const api::ProblemType& type : api::ProblemTypes()) {
    const std::string uri = api::ProblemTypeUri(type.status);
    const std::string heading =
        "<h1>" + std::to_string(type.status) + " " + api::ReasonPhrase(type.status) + "</h1>";
    EXPECT_NE(Call("GET", uri, "").body.find(heading), std::string::npos) << uri;
    EXPECT_NE(index.find("href=\"" + uri + "\""), std::string::npos) << uri;
  }
}

TEST_F(ProblemTypesApiTest, AnUnknownProblemTypeIsNotFound) {
  ExpectProblem(Call("GET", "/docs/problems/no-such-problem", ""), 404, "", "no-such-problem");
}

// A problem a real request gets: its type is the page of its status.
TEST_F(ProblemTypesApiTest, AProblemsTypeIsThePageOfItsStatus) {
  ClientResponse missing = Call("GET", "/v1/fields/999", viewer_);
  EXPECT_EQ(Json(missing)["type"], "/docs/problems/not-found");
  ExpectProblem(missing, 404);
  ClientResponse invalid =
      Call("POST", "/v1/missions", operator_, R"({"field_id":1,"swath_width_m":0})");
  EXPECT_EQ(Json(invalid)["type"], "/docs/problems/unprocessable-content");
}

TEST_F(ProblemTypesApiTest, TheDocumentDescribesTheProblemPages) {
  const json document = Json(Call("GET", "/v1/openapi.json", viewer_));
  const json& page = document["paths"]["/docs/problems/{slug}"]["get"];
  EXPECT_EQ(page["security"], json::array());
  EXPECT_TRUE(page["responses"]["200"]["content"].contains("text/html"));
  EXPECT_EQ(page["parameters"][0]["name"], "slug");
}

}  // namespace
}  // namespace furrow::testing
