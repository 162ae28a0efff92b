// The dashboard's routes against a real furrowd serving a web dir of the test's own: content
// types and caching of the static files, no way out of the web dir, the login form and its
// session cookie, the page behind it, cookie authentication of the API (same-origin writes
// only), sign-out, and the charts' LTTB downsampling of telemetry.
#include <stdlib.h>

#include <filesystem>
#include <fstream>

#include "server/api_fixture.h"
#include "server/run_support.h"
#include "storage/store.h"

namespace furrow::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr char kLoginPage[] =
    "<!doctype html><p id=\"login-error\" class=\"error\" hidden>not accepted</p>"
    "<form id=\"login-form\" method=\"POST\" action=\"/login\"><input id=\"token\" name=\"token\">"
    "<button type=\"submit\">Sign in</button></form>";

// A web dir with the files the dashboard has, and a secret file next to it.
class WebDir {
 public:
  WebDir() {
    char pattern[] = "/tmp/furrow-web-test-XXXXXX";
    root_ = ::mkdtemp(pattern);
    fs::create_directories(dir() + "/vendor/lib");
    Write("index.html", "<!doctype html><title>Furrow</title>");
    Write("login.html", kLoginPage);
    Write("app.js", "export const answer = 42;\n");
    Write("style.css", "body { margin: 0; }\n");
    Write("vendor/lib/chart.min.js", "var chart = 1;\n");
    std::ofstream(root_ + "/secret.txt") << "outside the web dir";
    fs::create_symlink(root_ + "/secret.txt", dir() + "/link.txt");
  }
  ~WebDir() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  std::string dir() const { return root_ + "/web"; }
  void Write(const std::string& relative, const std::string& text) const {
    fs::create_directories(fs::path(dir() + "/" + relative).parent_path());
    std::ofstream(dir() + "/" + relative) << text;
  }

 private:
  std::string root_;
};

class WebRoutesTest : public ApiTest {
 protected:
  FurrowdOptions Options() const override {
    FurrowdOptions options;
    options.args = {"--web-dir", web_.dir()};
    return options;
  }

  ClientResponse Get(const std::string& target, HeaderList headers = {}) {
    return Call("GET", target, "", "", std::move(headers));
  }

  // The form POST of furrowd's own login page, as a browser sends it.
  ClientResponse PostForm(const std::string& body,
                          HeaderList headers = {{"Sec-Fetch-Site", "same-origin"}}) {
    headers.emplace_back("Content-Type", "application/x-www-form-urlencoded");
    return Call("POST", "/login", "", body, std::move(headers));
  }

  // The Cookie header of a browser signed in with `token`.
  HeaderList SignedIn(const std::string& token) {
    ClientResponse signed_in = PostForm("token=" + token);
    EXPECT_EQ(signed_in.status, 303) << signed_in.body;
    return {{"Cookie", CookieOf(signed_in)}};
  }

  static std::string CookieOf(const ClientResponse& response) {
    const std::string set_cookie = response.Header("Set-Cookie");
    return set_cookie.substr(0, set_cookie.find(';'));
  }

  WebDir web_;
};

TEST_F(WebRoutesTest, StaticFilesHaveTheirContentTypesAndCaching) {
  ClientResponse script = Get("/static/app.js");
  ASSERT_EQ(script.status, 200) << script.body;
  EXPECT_EQ(script.body, "export const answer = 42;\n");
  EXPECT_EQ(script.Header("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(script.Header("Cache-Control"), "no-cache");
  EXPECT_EQ(script.Header("X-Content-Type-Options"), "nosniff");
  ClientResponse style = Get("/static/style.css");
  EXPECT_EQ(style.status, 200);
  EXPECT_EQ(style.Header("Content-Type"), "text/css; charset=utf-8");
  ClientResponse vendored = Get("/static/vendor/lib/chart.min.js");
  EXPECT_EQ(vendored.status, 200);
  EXPECT_EQ(vendored.Header("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_NE(vendored.Header("Cache-Control").find("max-age=31536000"), std::string::npos);
  ClientResponse html = Get("/static/login.html");
  EXPECT_EQ(html.Header("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(html.Header("Content-Security-Policy").find("default-src 'self'"), std::string::npos);
  // Revalidation: the ETag answers 304 without the body.
  const std::string etag = script.Header("ETag");
  ASSERT_FALSE(etag.empty());
  ClientResponse again = Get("/static/app.js", {{"If-None-Match", etag}});
  EXPECT_EQ(again.status, 304);
  EXPECT_TRUE(again.body.empty());
  web_.Write("app.js", "export const answer = 43;\n");
  EXPECT_EQ(Get("/static/app.js", {{"If-None-Match", etag}}).status, 200);
}

TEST_F(WebRoutesTest, MissingFilesAre404AndNothingOutsideTheWebDirIsServed) {
  ExpectProblem(Get("/static/nothing.js"), 404);
  ExpectProblem(Get("/static/"), 404);
  ExpectProblem(Get("/static/vendor"), 404);  // a directory
  for (const char* target :
       {"/static/../secret.txt", "/static/%2e%2e/secret.txt", "/static/vendor/../../secret.txt",
        "/static/link.txt", "/static/.hidden", "/static//etc/passwd"}) {
    SCOPED_TRACE(target);
    ClientResponse response = Get(target);
    EXPECT_EQ(response.status, 404) << response.body;
    EXPECT_EQ(response.body.find("outside the web dir"), std::string::npos);
  }
  ExpectProblem(Get("/static/..%2fsecret.txt"), 400);  // an encoded '/' is refused before routing
}

TEST_F(WebRoutesTest, ThePageNeedsATokenAndRedirectsToTheLogin) {
  ClientResponse anonymous = Get("/");
  EXPECT_EQ(anonymous.status, 303);
  EXPECT_EQ(anonymous.Header("Location"), "/login");
  EXPECT_EQ(Get("/", {{"Cookie", "furrow_session=wrong"}}).status, 303);
  EXPECT_EQ(Get("/", {{"Cookie", "furrow_session=" + viewer_}}).status, 303);  // not a session
  ClientResponse with_bearer = Call("GET", "/", viewer_);
  EXPECT_EQ(with_bearer.status, 200);
  EXPECT_EQ(with_bearer.body, "<!doctype html><title>Furrow</title>");
  EXPECT_EQ(with_bearer.Header("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(with_bearer.Header("Cache-Control").find("no-cache"), std::string::npos);
  const std::string session = SignedIn(viewer_).front().second;
  ClientResponse with_cookie = Get("/", {{"Cookie", "theme=dark; " + session}});
  EXPECT_EQ(with_cookie.status, 200);
  ClientResponse login = Get("/login");
  EXPECT_EQ(login.status, 200);
  EXPECT_EQ(login.body, kLoginPage);
  EXPECT_EQ(login.Header("Content-Type"), "text/html; charset=utf-8");
}

TEST_F(WebRoutesTest, LoginSetsAnHttpOnlyStrictSessionCookieThatAuthenticatesTheApi) {
  ClientResponse signed_in = PostForm("token=" + viewer_);
  ASSERT_EQ(signed_in.status, 303) << signed_in.body;
  EXPECT_EQ(signed_in.Header("Location"), "/");
  const std::string set_cookie = signed_in.Header("Set-Cookie");
  EXPECT_EQ(CookieOf(signed_in).rfind("furrow_session=", 0), 0u) << set_cookie;
  EXPECT_EQ(set_cookie.find(viewer_), std::string::npos) << "the cookie carries the token";
  EXPECT_NE(set_cookie.find("; HttpOnly"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; SameSite=Strict"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; Path=/"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; Max-Age=43200"), std::string::npos) << set_cookie;
  const HeaderList cookie = {{"Cookie", CookieOf(signed_in)}};
  EXPECT_EQ(Get("/", cookie).status, 200);
  EXPECT_EQ(Get("/v1/fields", cookie).status, 200);
  // The cookie carries the token's role, no more.
  ExpectProblem(Call("POST", "/v1/tokens", "", R"({"role":"admin"})",
                     {{"Cookie", CookieOf(signed_in)},
                      {"Sec-Fetch-Site", "same-origin"},
                      {"Content-Type", "application/json"}}),
                403, "", "role");
  // The link furrowd prints, GET /login?token=, opened from a terminal.
  ClientResponse link = Get("/login?token=" + admin_, {{"Sec-Fetch-Site", "none"}});
  EXPECT_EQ(link.status, 303);
  EXPECT_EQ(Get("/v1/tokens", {{"Cookie", CookieOf(link)}}).status, 200);
  // Followed from another site's page, it signs nobody in.
  ClientResponse followed = Get("/login?token=" + admin_, {{"Sec-Fetch-Site", "cross-site"}});
  ExpectProblem(followed, 403, "", "Sec-Fetch-Site");
  EXPECT_FALSE(followed.HasHeader("Set-Cookie"));
  // API routes stay problem+json 401 for a bad cookie, as for a bad bearer token.
  ExpectProblem(Get("/v1/fields", {{"Cookie", "furrow_session=wrong"}}), 401);
  ExpectProblem(Get("/v1/fields"), 401, "", "cookie");
  // An Authorization header wins over the cookie, even a wrong one.
  ExpectProblem(Call("GET", "/v1/fields", "fw_wrong", "", cookie), 401);
}

TEST_F(WebRoutesTest, CookieWritesMustComeFromFurrowdsOwnPages) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  const std::string cancel = "/v1/missions/" + std::to_string(mission) + "/cancel";
  HeaderList foreign = SignedIn(operator_);
  foreign.emplace_back("Origin", "http://127.0.0.1:1");  // a page on another port
  ExpectProblem(Call("POST", cancel, "", "", foreign), 403, "", "Origin");
  EXPECT_EQ(Json(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_))["status"],
            "planned");
  HeaderList own = SignedIn(operator_);
  own.emplace_back("Sec-Fetch-Site", "same-origin");
  ClientResponse cancelled = Call("POST", cancel, "", "", own);
  EXPECT_EQ(cancelled.status, 202) << cancelled.body;
  EXPECT_EQ(Json(cancelled)["status"], "cancelled");
}

TEST_F(WebRoutesTest, SignOutEndsTheSession) {
  HeaderList cookie = SignedIn(viewer_);
  ASSERT_EQ(Get("/v1/fields", cookie).status, 200);
  cookie.emplace_back("Sec-Fetch-Site", "same-origin");
  ClientResponse out = Call("POST", "/logout", "", "", cookie);
  EXPECT_EQ(out.status, 303) << out.body;
  EXPECT_EQ(out.Header("Location"), "/login");
  EXPECT_NE(out.Header("Set-Cookie").find("Max-Age=0"), std::string::npos);
  ExpectProblem(Get("/v1/fields", cookie), 401, "", "sign in again");
}

TEST_F(WebRoutesTest, ABadTokenShowsTheFormAgainWithTheError) {
  for (const ClientResponse& response :
       {PostForm("token=fw_wrong"), PostForm("token="), PostForm("other=1"),
        PostForm("token=a%3Bb%3D"), Get("/login?token=fw_wrong", {{"Sec-Fetch-Site", "none"}})}) {
    EXPECT_EQ(response.status, 401) << response.body;
    EXPECT_FALSE(response.HasHeader("Set-Cookie"));
    EXPECT_EQ(response.Header("Content-Type"), "text/html; charset=utf-8");
    EXPECT_NE(response.body.find("id=\"login-form\""), std::string::npos);
    EXPECT_NE(response.body.find("<p id=\"login-error\" class=\"error\">"), std::string::npos)
        << response.body;
  }
  ExpectProblem(Call("POST", "/login", "", "{\"token\":\"x\"}"), 415);
  ExpectProblem(PostForm("token=" + viewer_, {{"Origin", "http://elsewhere"}}), 403, "", "Origin");
  ExpectProblem(PostForm("token=%zz"), 400);
}

TEST_F(WebRoutesTest, DashboardRoutesAreDocumentedAsInternal) {
  const json document = Json(Call("GET", "/v1/openapi.json", viewer_));
  for (const auto& [path, method] :
       std::vector<std::pair<std::string, std::string>>{{"/", "get"},
                                                        {"/login", "get"},
                                                        {"/login", "post"},
                                                        {"/logout", "post"},
                                                        {"/static/{path}", "get"}}) {
    EXPECT_EQ(document["paths"][path][method].value("x-furrow-internal", false), true)
        << path << " " << method;
  }
  EXPECT_FALSE(document["paths"]["/v1/fields"]["get"].contains("x-furrow-internal"));
}

TEST_F(WebRoutesTest, ChartTelemetryIsDownsampledWithLttbKeepingTheEndsAndPeaks) {
  const int64_t mission = CreateMission(CreateField(PaperFieldJson()));
  {
    StatusOr<std::unique_ptr<storage::Store>> store =
        storage::Store::Open({daemon_->database_path()});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    std::vector<storage::TelemetryRow> rows;
    for (int64_t seq = 0; seq < 5000; ++seq) {
      const double lateral_m = seq == 3333 ? 0.25 : 0.001 * std::sin(0.01 * seq);
      rows.push_back({mission, seq, 0.05 * seq, 0, 0, 0, 0.5, lateral_m, 0, 0, std::nullopt});
    }
    furrow::testing::StoreEndedRun(**store, mission, std::move(rows));
  }
  const std::string base = "/v1/missions/" + std::to_string(mission) + "/telemetry";
  const json chart = Json(Call("GET", base + "?downsample=lttb&points=300", viewer_));
  const json& samples = chart["samples"];
  ASSERT_EQ(samples.size(), 300u);
  EXPECT_EQ(chart["downsampled_from"], 5000);
  EXPECT_EQ(samples.front()["seq"], 0);
  EXPECT_EQ(samples.back()["seq"], 4999);
  EXPECT_TRUE(chart["next_after_seq"].is_null());
  bool peak = false;
  for (const json& sample : samples) peak = peak || sample["seq"] == 3333;
  EXPECT_TRUE(peak);
  // A page of rows, downsampled, pages on like a plain read.
  const json page = Json(Call("GET", base + "?downsample=lttb&points=10&limit=1000", viewer_));
  EXPECT_EQ(page["samples"].size(), 10u);
  EXPECT_EQ(page["next_after_seq"], 999);
  ClientResponse csv =
      Call("GET", base + "?downsample=lttb&points=50", viewer_, "", {{"Accept", "text/csv"}});
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 51);
  ExpectProblem(Call("GET", base + "?downsample=lttb&points=1", viewer_), 400, "", "points");
  ExpectProblem(Call("GET", base + "?downsample=mean", viewer_), 400, "", "lttb");
  ExpectProblem(Call("GET", base + "?downsample=lttb&every=5", viewer_), 400, "", "every");
  ExpectProblem(Call("GET", base + "?points=5", viewer_), 400, "", "points");
}

}  // namespace
}  // namespace furrow::testing
