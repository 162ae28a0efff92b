// Authentication and authorisation against a real furrowd: the role matrix on every route of
// the OpenAPI document, tokens (create, list, revoke, the first-start admin token), and the
// OpenAPI document itself matching the routes served.
#include <sys/stat.h>

#include <set>

#include "server/api_fixture.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

using AuthApiTest = ApiTest;

struct Operation {
  std::string method;  // upper case
  std::string path;    // template
  std::string role;    // "" when open
};

std::vector<Operation> DocumentedOperations(const json& document) {
  std::vector<Operation> operations;
  for (const auto& [path, methods] : document["paths"].items()) {
    for (const auto& [method, operation] : methods.items()) {
      // The dashboard's pages (web_routes_test.cc) are not API operations.
      if (operation.value("x-furrow-internal", false)) continue;
      std::string upper = method;
      for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      operations.push_back({upper, path, operation.value("x-furrow-role", "")});
    }
  }
  return operations;
}

// The path with `id` for each of its parameters ({id}, {slug}).
std::string Concrete(std::string path, const std::string& id) {
  for (std::size_t at = path.find('{'); at != std::string::npos; at = path.find('{', at)) {
    path.replace(at, path.find('}', at) - at + 1, id);
  }
  return path;
}

int Rank(const std::string& role) {
  if (role == "viewer") return 1;
  if (role == "operator") return 2;
  if (role == "admin") return 3;
  return 0;
}

TEST_F(AuthApiTest, EveryRouteEnforcesItsRole) {
  const json document = Json(Call("GET", "/v1/openapi.json", viewer_));
  const std::vector<Operation> operations = DocumentedOperations(document);
  ASSERT_GE(operations.size(), 14u);
  const std::vector<std::pair<std::string, std::string>> callers = {
      {"", ""}, {"viewer", viewer_}, {"operator", operator_}, {"admin", admin_}};
  for (const Operation& op : operations) {
    // A missing id keeps writes harmless: an allowed call then ends in 404 or 4xx validation.
    const std::string target = Concrete(op.path, "999999");
    for (const auto& [role, token] : callers) {
      SCOPED_TRACE(op.method + " " + target + " as " + (role.empty() ? "anonymous" : role));
      ClientResponse response = Call(op.method, target, token, op.method == "POST" ? "{}" : "");
      if (op.role.empty()) {
        // Open: served to anyone; a made-up path parameter names nothing.
        EXPECT_EQ(response.status, op.path.find('{') == std::string::npos ? 200 : 404);
      } else if (token.empty()) {
        EXPECT_EQ(response.status, 401);
        EXPECT_EQ(response.Header("WWW-Authenticate").rfind("Bearer", 0), 0u);
        EXPECT_EQ(response.Header("Content-Type"), "application/problem+json");
      } else if (Rank(role) < Rank(op.role)) {
        EXPECT_EQ(response.status, 403) << response.body;
        EXPECT_EQ(response.Header("Content-Type"), "application/problem+json");
      } else {
        EXPECT_NE(response.status, 401) << response.body;
        EXPECT_NE(response.status, 403) << response.body;
      }
    }
  }
}

TEST_F(AuthApiTest, BadTokensAre401) {
  ExpectProblem(Call("GET", "/v1/fields", "fw_not-a-token"), 401);
  ClientResponse basic = Call("GET", "/v1/fields", "", "", {{"Authorization", "Basic YTpi"}});
  EXPECT_EQ(basic.status, 401);
  EXPECT_FALSE(basic.Header("WWW-Authenticate").empty());
}

TEST_F(AuthApiTest, TokensAreListedWithoutSecretsAndRevokedAtOnce) {
  ClientResponse created = Call("POST", "/v1/tokens", admin_, R"({"role":"viewer","name":"ci"})");
  ASSERT_EQ(created.status, 201) << created.body;
  const json token = Json(created);
  const std::string secret = token["token"];
  EXPECT_EQ(secret.rfind("fw_", 0), 0u);
  EXPECT_EQ(Call("GET", "/v1/fields", secret).status, 200);
  const std::string listed = Call("GET", "/v1/tokens", admin_).body;
  EXPECT_EQ(listed.find(secret), std::string::npos);
  EXPECT_EQ(Json(Call("GET", "/v1/tokens", admin_))["tokens"].size(), 4u);  // admin + 3
  EXPECT_EQ(Call("DELETE", "/v1/tokens/" + token["id"].dump(), admin_).status, 204);
  ExpectProblem(Call("GET", "/v1/fields", secret), 401);
  ExpectProblem(Call("POST", "/v1/tokens", admin_, R"({"role":"root"})"), 422, "/role");
  ExpectProblem(Call("POST", "/v1/tokens", admin_, R"({"name":"x"})"), 422, "/role");
  ExpectProblem(Call("POST", "/v1/tokens", admin_, R"({"role":"viewer","x":1})"), 422, "/x");
}

TEST_F(AuthApiTest, FirstStartWritesTheAdminTokenPrivatelyAndLogsOnlyItsPath) {
  const std::string path = daemon_->data_dir() + "/admin.token";
  struct stat info {};
  ASSERT_EQ(::stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0600u);
  EXPECT_EQ(daemon_->StderrText().find(admin_), std::string::npos) << "token in the log";
  EXPECT_NE(daemon_->StderrText().find(path), std::string::npos);
  // A restart with tokens present creates no new one.
  ASSERT_TRUE(daemon_->Restart().ok());
  EXPECT_EQ(Call("GET", "/v1/fields", admin_).status, 200);
  EXPECT_EQ(Json(Call("GET", "/v1/tokens", admin_))["tokens"].size(), 3u);
}

TEST_F(AuthApiTest, TokenCreatedOnTheCommandLineWorks) {
  CommandResult created =
      RunFurrowd({"token", "create", "--role", "operator", "--data-dir", daemon_->data_dir()});
  ASSERT_EQ(created.exit_code, 0) << created.stderr_text;
  std::string token = created.stdout_text;
  while (!token.empty() && (token.back() == '\n' || token.back() == ' ')) token.pop_back();
  ASSERT_EQ(token.rfind("fw_", 0), 0u) << token;
  EXPECT_EQ(Call("POST", "/v1/fields", token, PaperFieldJson()).status, 201);
  EXPECT_EQ(Call("POST", "/v1/tokens", token, R"({"role":"viewer"})").status, 403);
}

// `furrowd openapi` (what the openapi_valid ctest validates) prints the served document.
TEST_F(AuthApiTest, OpenApiCommandPrintsTheServedDocument) {
  CommandResult printed = RunFurrowd({"openapi"});
  ASSERT_EQ(printed.exit_code, 0) << printed.stderr_text;
  const json served = Json(Call("GET", "/v1/openapi.json", viewer_));
  EXPECT_EQ(json::parse(printed.stdout_text), served);
  EXPECT_EQ(served["openapi"], "3.1.0");
}

TEST_F(AuthApiTest, OpenApiDocumentsExactlyTheRoutesServed) {
  const json document = Json(Call("GET", "/v1/openapi.json", viewer_));
  EXPECT_EQ(document["openapi"].get<std::string>().rfind("3.", 0), 0u);
  std::set<std::string> documented;
  for (const Operation& op : DocumentedOperations(document)) {
    documented.insert(op.method + " " + op.path);
    // Served: the answer is not "no route" (404 from the router) or 405.
    ClientResponse response =
        Call(op.method, Concrete(op.path, "999999"), admin_, op.method == "POST" ? "{}" : "");
    EXPECT_NE(response.status, 405) << op.method << " " << op.path;
    if (response.status == 404) {
      EXPECT_EQ(response.body.find("no route"), std::string::npos) << op.method << " " << op.path;
    }
    std::string lower = op.method;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_FALSE(document["paths"][op.path][lower]["responses"].empty());
  }
  // The routes this issue promises, each documented.
  const std::set<std::string> promised = {"GET /healthz",
                                          "GET /metrics",
                                          "GET /v1/openapi.json",
                                          "POST /v1/fields",
                                          "GET /v1/fields",
                                          "GET /v1/fields/{id}",
                                          "DELETE /v1/fields/{id}",
                                          "POST /v1/missions",
                                          "GET /v1/missions",
                                          "GET /v1/missions/{id}",
                                          "GET /v1/missions/{id}/telemetry",
                                          "GET /v1/missions/{id}/report",
                                          "POST /v1/tokens",
                                          "GET /v1/tokens",
                                          "DELETE /v1/tokens/{id}"};
  for (const std::string& route : promised) EXPECT_TRUE(documented.count(route)) << route;
  // And nothing undocumented answers: a wrong method on a documented path is 405 with Allow.
  ClientResponse wrong = Call("PUT", "/v1/fields", admin_, "{}");
  EXPECT_EQ(wrong.status, 405);
  EXPECT_EQ(wrong.Header("Allow"), "POST, GET, HEAD");
  ExpectProblem(Call("GET", "/v1/nothing", admin_), 404, "", "no route");
}

}  // namespace
}  // namespace furrow::testing
