// Browser sessions through the service in-process, over a real SQLite store and a clock the
// test moves: signing in stores a session (the cookie carries its id, never the token), the
// cookie's flags, expiry, sign-out, a revoked token's sessions, the same-origin rule for writes
// authenticated by the cookie (bearer tokens unaffected), and login CSRF.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "api/service.h"
#include "storage/store.h"

namespace furrow::api {
namespace {

namespace fs = std::filesystem;
using storage::MissionStatus;
using storage::Role;
using Headers = std::map<std::string, std::string>;

constexpr int64_t kLifetimeS = 3600;
constexpr char kOwnOrigin[] = "http://127.0.0.1:8080";
const Headers kSameOrigin = {{"sec-fetch-site", "same-origin"}};

// The fleet's part of a cancel: a planned mission goes to cancelled in the store.
class StoreFleet : public Fleet {
 public:
  explicit StoreFleet(storage::Store& store) : store_(store) {}
  Status Dispatch(int64_t, const std::string&) override {
    return Status(StatusCode::kFailedPrecondition, "no robots here");
  }
  Status Cancel(int64_t mission_id) override {
    return store_.UpdateMissionStatus(mission_id, MissionStatus::kCancelled).status();
  }
  Status Pause(int64_t) override { return Status(StatusCode::kFailedPrecondition, "no robots"); }
  Status Resume(int64_t) override { return Status(StatusCode::kFailedPrecondition, "no robots"); }
  StatusOr<int64_t> ResumeRun(int64_t, const RunResume&) override {
    return Status(StatusCode::kFailedPrecondition, "no robots");
  }
  std::vector<RobotView> ListRobots() override { return {}; }
  StatusOr<RobotView> GetRobot(const std::string& id) override {
    return Status::NotFound("robot " + id + " not found");
  }
  std::unique_ptr<Subscription> Subscribe(int64_t, double,
                                          std::function<void(const FleetEvent&)>) override {
    return nullptr;
  }

 private:
  storage::Store& store_;
};

class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/furrow-session-test-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
    fs::create_directories(dir_ / "web");
    std::ofstream(dir_ / "web" / "index.html") << "<!doctype html><title>Furrow</title>";
    std::ofstream(dir_ / "web" / "login.html")
        << "<p id=\"login-error\" hidden>no</p><form id=\"login-form\"></form>";
    storage::StoreOptions store_options;
    store_options.path = (dir_ / "furrow.db").string();
    StatusOr<std::unique_ptr<storage::Store>> store = storage::Store::Open(store_options);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(*store);
    fleet_ = std::make_unique<StoreFleet>(*store_);
    ServiceOptions options;
    options.store = store_.get();
    options.fleet = fleet_.get();
    options.web_dir = (dir_ / "web").string();
    options.session_lifetime_s = kLifetimeS;
    options.now_unix_ms = [this] { return now_unix_ms_.load(); };
    service_ = NewService(options);
    admin_ = *CreateToken(*store_, Role::kAdmin, "admin");
    operator_ = *CreateToken(*store_, Role::kOperator, "operator");
    viewer_ = *CreateToken(*store_, Role::kViewer, "viewer");
  }
  void TearDown() override {
    service_.reset();
    store_.reset();
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  HttpResponse Send(const std::string& method, const std::string& target, Headers headers = {},
                    const std::string& body = "") {
    HttpRequest request;
    request.method = method;
    request.target = target;
    request.headers = std::move(headers);
    request.headers.emplace("host", "127.0.0.1:8080");
    request.body = body;
    request.tls = https_;
    return service_->Handle(request);
  }

  // The form POST of furrowd's own login page (a same-origin navigation).
  HttpResponse SignIn(const std::string& token, Headers headers = kSameOrigin) {
    headers["content-type"] = "application/x-www-form-urlencoded";
    return Send("POST", "/login", std::move(headers), "token=" + token);
  }

  // The session id of a signed-in browser ("" when the sign-in failed).
  std::string SignedIn(const std::string& token) {
    HttpResponse response = SignIn(token);
    EXPECT_EQ(response.status, 303) << response.body;
    return CookieValue(response);
  }

  static std::string CookieValue(const HttpResponse& response) {
    const std::string set_cookie(response.Header("Set-Cookie"));
    const std::string prefix = "furrow_session=";
    if (set_cookie.rfind(prefix, 0) != 0) return "";
    return set_cookie.substr(prefix.size(), set_cookie.find(';') - prefix.size());
  }

  static Headers WithCookie(const std::string& session, Headers headers = {}) {
    headers["cookie"] = "theme=dark; furrow_session=" + session;
    return headers;
  }

  int64_t PlannedMission() {
    storage::FieldRecord field;
    field.name = "north";
    field.field_json = "{}";
    StatusOr<storage::InsertOutcome> inserted_field = store_->InsertField(field);
    EXPECT_TRUE(inserted_field.ok());
    storage::MissionRecord mission;
    mission.field_id = inserted_field->id;
    mission.request_json = "{}";
    mission.document = "{}";
    StatusOr<storage::InsertOutcome> inserted = store_->InsertMission(mission);
    EXPECT_TRUE(inserted.ok());
    return inserted->id;
  }

  MissionStatus StatusOf(int64_t mission) { return store_->GetMission(mission)->status; }

  static std::string Detail(const HttpResponse& response) {
    EXPECT_EQ(response.Header("Content-Type"), "application/problem+json") << response.body;
    return nlohmann::json::parse(response.body, nullptr, false).value("detail", "");
  }

  fs::path dir_;
  bool https_ = false;
  std::atomic<int64_t> now_unix_ms_{1700000000000};
  std::unique_ptr<storage::Store> store_;
  std::unique_ptr<StoreFleet> fleet_;
  std::unique_ptr<Service> service_;
  std::string admin_, operator_, viewer_;
};

TEST_F(SessionTest, SignInSetsAnHttpOnlyStrictCookieWithARandomSessionIdNotTheToken) {
  HttpResponse response = SignIn(viewer_);
  ASSERT_EQ(response.status, 303) << response.body;
  EXPECT_EQ(response.Header("Location"), "/");
  const std::string set_cookie(response.Header("Set-Cookie"));
  EXPECT_EQ(set_cookie.find(viewer_), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; Path=/"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; HttpOnly"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; SameSite=Strict"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; Max-Age=3600"), std::string::npos) << set_cookie;
  EXPECT_EQ(set_cookie.find("Secure"), std::string::npos) << "plain HTTP: " << set_cookie;
  const std::string session = CookieValue(response);
  EXPECT_EQ(session.size(), 43u);  // 32 random bytes, base64url
  // Each sign-in is a new session.
  EXPECT_NE(SignedIn(viewer_), session);
  // The session works with the token's role, no more.
  EXPECT_EQ(Send("GET", "/", WithCookie(session)).status, 200);
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(session)).status, 200);
  EXPECT_EQ(
      Send("POST", "/v1/tokens", WithCookie(session, kSameOrigin), R"({"role":"admin"})").status,
      403);
  // The store keeps the id's hash only.
  EXPECT_EQ(store_->FindSessionByHash(session).status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(store_->FindSessionByHash(Sha256Hex(session)).ok());
  // A token is no longer accepted as the cookie.
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(viewer_)).status, 401);
}

// The header check names who a request's credential belongs to: a token and the browser
// sessions signed in with it are one caller (the server's per-token connection limit counts
// them together), another token is another, and no valid credential is nobody.
TEST_F(SessionTest, ATokenAndItsSessionsAreOneCallerAtTheHeader) {
  auto caller = [this](Headers headers) {
    HttpRequest request;
    request.method = "GET";
    request.target = "/v1/fields";
    request.headers = std::move(headers);
    request.headers.emplace("host", "127.0.0.1:8080");
    return service_->Admit(request).caller;
  };
  const std::string by_token = caller({{"authorization", "Bearer " + viewer_}});
  EXPECT_FALSE(by_token.empty());
  EXPECT_EQ(caller(WithCookie(SignedIn(viewer_))), by_token);
  EXPECT_NE(caller({{"authorization", "Bearer " + operator_}}), by_token);
  EXPECT_EQ(caller({{"authorization", "Bearer fw_not_a_token"}}), "");
  EXPECT_EQ(caller({}), "");
}

TEST_F(SessionTest, OverHttpsTheCookieIsSecureAndTheOwnOriginIsHttps) {
  TearDown();
  https_ = true;
  SetUp();
  HttpResponse response = SignIn(operator_);
  EXPECT_NE(response.Header("Set-Cookie").find("; Secure"), std::string::npos);
  const std::string session = CookieValue(response);
  const int64_t mission = PlannedMission();
  const std::string cancel = "/v1/missions/" + std::to_string(mission) + "/cancel";
  EXPECT_EQ(Send("POST", cancel, WithCookie(session, {{"origin", kOwnOrigin}})).status, 403);
  EXPECT_EQ(
      Send("POST", cancel, WithCookie(session, {{"origin", "https://127.0.0.1:8080"}})).status,
      202);
}

TEST_F(SessionTest, ACrossOriginCancelWithTheCookieIsRefusedAndTheMissionStaysPlanned) {
  const std::string session = SignedIn(operator_);
  const int64_t mission = PlannedMission();
  const std::string cancel = "/v1/missions/" + std::to_string(mission) + "/cancel";
  // Another port of the same host is same-site, not same-origin: the cookie goes along, the
  // request must still be refused.
  for (const Headers& foreign :
       {Headers{{"sec-fetch-site", "same-site"}}, Headers{{"sec-fetch-site", "cross-site"}},
        Headers{{"origin", "http://127.0.0.1:9999"}}, Headers{{"origin", "null"}}, Headers{}}) {
    HttpResponse response = Send("POST", cancel, WithCookie(session, foreign));
    EXPECT_EQ(response.status, 403) << response.body;
    EXPECT_FALSE(Detail(response).empty());
    EXPECT_EQ(StatusOf(mission), MissionStatus::kPlanned);
  }
  EXPECT_NE(Detail(Send("POST", cancel, WithCookie(session, {{"sec-fetch-site", "same-site"}})))
                .find("Sec-Fetch-Site: same-site"),
            std::string::npos);
  EXPECT_NE(Detail(Send("POST", cancel, WithCookie(session, {{"origin", "http://evil:8080"}})))
                .find("Origin: http://evil:8080"),
            std::string::npos);
  // Reads need no origin: an EventSource or a link may open them.
  EXPECT_EQ(Send("GET", "/v1/missions/" + std::to_string(mission), WithCookie(session)).status,
            200);
  // Other writes are held to the same rule.
  EXPECT_EQ(Send("DELETE", "/v1/fields/1", WithCookie(session, {{"origin", "http://evil"}})).status,
            403);
  EXPECT_TRUE(store_->GetField(1).ok());
}

TEST_F(SessionTest, ASameOriginCancelWithTheCookieIsAccepted) {
  const std::string session = SignedIn(operator_);
  const int64_t first = PlannedMission(), second = PlannedMission();
  EXPECT_EQ(Send("POST", "/v1/missions/" + std::to_string(first) + "/cancel",
                 WithCookie(session, kSameOrigin))
                .status,
            202);
  EXPECT_EQ(StatusOf(first), MissionStatus::kCancelled);
  // A browser without Sec-Fetch-Site: its Origin must be furrowd's own.
  EXPECT_EQ(Send("POST", "/v1/missions/" + std::to_string(second) + "/cancel",
                 WithCookie(session, {{"origin", kOwnOrigin}}))
                .status,
            202);
  EXPECT_EQ(StatusOf(second), MissionStatus::kCancelled);
}

TEST_F(SessionTest, BearerTokenRequestsNeedNoOrigin) {
  const int64_t mission = PlannedMission();
  HttpResponse response =
      Send("POST", "/v1/missions/" + std::to_string(mission) + "/cancel",
           {{"authorization", "Bearer " + operator_}, {"sec-fetch-site", "cross-site"}});
  EXPECT_EQ(response.status, 202) << response.body;
  EXPECT_EQ(StatusOf(mission), MissionStatus::kCancelled);
  // The Authorization header wins over a cookie, even a signed-in one.
  const std::string session = SignedIn(admin_);
  EXPECT_EQ(
      Send("GET", "/v1/fields", WithCookie(session, {{"authorization", "Bearer fw_wrong"}})).status,
      401);
}

TEST_F(SessionTest, ACrossSiteLoginIsRefusedAndKeepsTheCookie) {
  const std::string admin_session = SignedIn(admin_);
  for (const Headers& foreign :
       {Headers{{"sec-fetch-site", "cross-site"}}, Headers{{"sec-fetch-site", "same-site"}},
        Headers{{"origin", "http://127.0.0.1:9999"}}, Headers{}}) {
    HttpResponse response = SignIn(viewer_, WithCookie(admin_session, foreign));
    EXPECT_EQ(response.status, 403) << response.body;
    EXPECT_TRUE(response.Header("Set-Cookie").empty());
  }
  // The sign-in link followed from another page is refused too; opened directly it works.
  for (const Headers& followed : {Headers{{"sec-fetch-site", "cross-site"}},
                                  Headers{{"sec-fetch-site", "same-site"}}, Headers{}}) {
    HttpResponse response =
        Send("GET", "/login?token=" + viewer_, WithCookie(admin_session, followed));
    EXPECT_EQ(response.status, 403) << response.body;
    EXPECT_TRUE(response.Header("Set-Cookie").empty());
    EXPECT_NE(Detail(response).find("paste"), std::string::npos);
  }
  // The admin's session is untouched.
  EXPECT_EQ(Send("GET", "/v1/tokens", WithCookie(admin_session)).status, 200);
  HttpResponse link = Send("GET", "/login?token=" + viewer_, {{"sec-fetch-site", "none"}});
  EXPECT_EQ(link.status, 303) << link.body;
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(CookieValue(link))).status, 200);
}

TEST_F(SessionTest, ASessionExpiresAfterItsLifetime) {
  const std::string session = SignedIn(viewer_);
  now_unix_ms_ += kLifetimeS * 1000 - 1;
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(session)).status, 200);
  now_unix_ms_ += 1;
  HttpResponse expired = Send("GET", "/v1/fields", WithCookie(session));
  EXPECT_EQ(expired.status, 401);
  EXPECT_NE(Detail(expired).find("sign in again"), std::string::npos);
  HttpResponse page = Send("GET", "/", WithCookie(session));
  EXPECT_EQ(page.status, 303);
  EXPECT_EQ(page.Header("Location"), "/login");
}

TEST_F(SessionTest, SignOutEndsTheSessionAndRemovesTheCookie) {
  const std::string session = SignedIn(viewer_);
  const std::string other_browser = SignedIn(viewer_);
  // Not from another site's page.
  EXPECT_EQ(Send("POST", "/logout", WithCookie(session, {{"sec-fetch-site", "cross-site"}})).status,
            403);
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(session)).status, 200);
  HttpResponse out = Send("POST", "/logout", WithCookie(session, kSameOrigin));
  EXPECT_EQ(out.status, 303) << out.body;
  EXPECT_EQ(out.Header("Location"), "/login");
  const std::string cleared(out.Header("Set-Cookie"));
  EXPECT_EQ(cleared.rfind("furrow_session=;", 0), 0u) << cleared;
  EXPECT_NE(cleared.find("Max-Age=0"), std::string::npos) << cleared;
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(session)).status, 401);
  EXPECT_EQ(store_->FindSessionByHash(Sha256Hex(session)).status().code(), StatusCode::kNotFound);
  // Only that browser's session ends.
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(other_browser)).status, 200);
}

TEST_F(SessionTest, ASignInEndsTheBrowsersPreviousSession) {
  const std::string first = SignedIn(viewer_);
  HttpResponse again = SignIn(admin_, WithCookie(first, kSameOrigin));
  ASSERT_EQ(again.status, 303);
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(first)).status, 401);
  EXPECT_EQ(Send("GET", "/v1/tokens", WithCookie(CookieValue(again))).status, 200);
}

TEST_F(SessionTest, ARevokedTokensSessionsAreRefused) {
  const std::string session = SignedIn(viewer_);
  ASSERT_EQ(Send("GET", "/v1/fields", WithCookie(session)).status, 200);
  const int64_t viewer_id = store_->FindTokenByHash(Sha256Hex(viewer_))->id;
  HttpResponse revoked = Send("DELETE", "/v1/tokens/" + std::to_string(viewer_id),
                              {{"authorization", "Bearer " + admin_}});
  ASSERT_EQ(revoked.status, 204) << revoked.body;
  EXPECT_EQ(Send("GET", "/v1/fields", WithCookie(session)).status, 401);
  EXPECT_EQ(Send("GET", "/", WithCookie(session)).status, 303);
}

}  // namespace
}  // namespace furrow::api
