// A fixture for tests of the v1 API against a real furrowd process on an ephemeral port with a
// fresh data dir, through the test HTTP client: tokens of every role, and helpers that create
// fields and missions and check problem responses.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "api/http.h"
#include "storage/store.h"
#include "support/furrowd_process.h"
#include "support/http_client.h"

namespace furrow::testing {

inline std::string ReadSourceFile(const std::string& relative) {
  std::ifstream in(std::string(FURROW_SOURCE_DIR) + "/" + relative);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::string PaperFieldJson() {
  return ReadSourceFile("deploy/examples/paper-field.json");
}

// A 24 m x 15 m rectangle near 11.0 E, 48.0 N with one obstacle, as a GeoJSON Feature.
inline nlohmann::json GeoFieldFeature() {
  const double lon0 = 11.0, lat0 = 48.0;
  const double dlon = 24.0 / 74418.0, dlat = 15.0 / 111195.0;  // metres to degrees at 48 N
  auto at = [&](double fx, double fy) {
    return nlohmann::json::array({lon0 + fx * dlon, lat0 + fy * dlat});
  };
  return {{"type", "Feature"},
          {"properties", {{"name", "geo-field"}}},
          {"geometry",
           {{"type", "Polygon"},
            {"coordinates",
             {{at(0, 0), at(1, 0), at(1, 1), at(0, 1), at(0, 0)},
              {at(0.25, 0.2), at(0.25, 0.6), at(0.4, 0.6), at(0.4, 0.2), at(0.25, 0.2)}}}}}};
}

class ApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<std::unique_ptr<FurrowdProcess>> started = FurrowdProcess::Start(Options());
    ASSERT_TRUE(started.ok()) << started.status().ToString();
    daemon_ = std::move(started).value();
    admin_ = daemon_->admin_token();
    ASSERT_FALSE(admin_.empty());
    operator_ = NewToken("operator");
    viewer_ = NewToken("viewer");
  }

  virtual FurrowdOptions Options() const { return {}; }

  // A second connection to furrowd's database, for tests that store rows behind its back.
  std::unique_ptr<storage::Store> OpenStore() {
    StatusOr<std::unique_ptr<storage::Store>> store =
        storage::Store::Open({daemon_->database_path()});
    EXPECT_TRUE(store.ok()) << store.status().ToString();
    return store.ok() ? std::move(store).value() : nullptr;
  }

  std::string NewToken(const std::string& role) {
    ClientResponse created = Call("POST", "/v1/tokens", admin_, R"({"role":")" + role + "\"}");
    EXPECT_EQ(created.status, 201) << created.body;
    return nlohmann::json::parse(created.body).value("token", "");
  }

  // One request on a new connection; fails the test when the transport fails.
  ClientResponse Call(const std::string& method, const std::string& target,
                      const std::string& token, const std::string& body = "",
                      HeaderList headers = {}) {
    if (!token.empty()) headers.push_back(Bearer(token));
    bool has_type = false;
    for (const auto& [name, value] : headers) has_type = has_type || name == "Content-Type";
    if (!body.empty() && !has_type) headers.emplace_back("Content-Type", "application/json");
    HttpClient client = daemon_->Client();
    StatusOr<ClientResponse> response = client.Request(method, target, headers, body);
    EXPECT_TRUE(response.ok()) << method << " " << target << ": " << response.status().ToString();
    return response.ok() ? std::move(response).value() : ClientResponse{};
  }

  nlohmann::json Json(const ClientResponse& response) {
    nlohmann::json parsed = nlohmann::json::parse(response.body, nullptr, false);
    EXPECT_FALSE(parsed.is_discarded()) << response.body.substr(0, 200);
    return parsed;
  }

  int64_t CreateField(const std::string& body) {
    ClientResponse created = Call("POST", "/v1/fields", operator_, body);
    EXPECT_EQ(created.status, 201) << created.body;
    return created.status == 201 ? Json(created)["id"].get<int64_t>() : 0;
  }

  int64_t CreateMission(int64_t field_id, nlohmann::json request = nlohmann::json::object()) {
    request["field_id"] = field_id;
    if (!request.contains("order")) request["order"] = "paper";
    ClientResponse created = Call("POST", "/v1/missions", operator_, request.dump());
    EXPECT_EQ(created.status, 201) << created.body;
    return created.status == 201 ? Json(created)["id"].get<int64_t>() : 0;
  }

  // A problem+json response with `status` (and `pointer`, when given), then proof that the
  // daemon still serves.
  void ExpectProblem(const ClientResponse& response, int status, const std::string& pointer = "",
                     const std::string& detail_part = "") {
    EXPECT_EQ(response.status, status) << response.body;
    EXPECT_EQ(response.Header("Content-Type"), "application/problem+json") << response.body;
    nlohmann::json problem = nlohmann::json::parse(response.body, nullptr, false);
    ASSERT_TRUE(problem.is_object()) << response.body;
    EXPECT_EQ(problem.value("status", 0), status);
    EXPECT_FALSE(problem.value("title", "").empty());
    EXPECT_FALSE(problem.value("detail", "").empty());
    EXPECT_EQ(problem.value("type", ""), api::ProblemTypeUri(status));
    ExpectProblemTypeResolves(problem.value("type", ""));
    EXPECT_TRUE(problem.contains("instance"));
    if (!pointer.empty()) {
      EXPECT_EQ(problem.value("pointer", ""), pointer) << response.body;
    }
    if (!detail_part.empty()) {
      EXPECT_NE(problem.value("detail", "").find(detail_part), std::string::npos)
          << problem.value("detail", "");
    }
    ExpectStillServing();
  }

  // A problem's `type` is furrowd's own page (open to everyone), or about:blank.
  void ExpectProblemTypeResolves(const std::string& type) {
    if (type == "about:blank") return;
    ClientResponse page = Call("GET", type, "");
    EXPECT_EQ(page.status, 200) << type;
    EXPECT_EQ(page.Header("Content-Type"), "text/html; charset=utf-8") << type;
  }

  void ExpectStillServing() {
    ClientResponse health = Call("GET", "/healthz", "");
    EXPECT_EQ(health.status, 200);
    EXPECT_EQ(health.body, R"({"status":"ok"})");
  }

  // How many fields / missions the API lists (to show that nothing was half-written).
  std::size_t Count(const std::string& collection) {
    ClientResponse listed = Call("GET", "/v1/" + collection + "?page_size=500", viewer_);
    EXPECT_EQ(listed.status, 200) << listed.body;
    return Json(listed)[collection].size();
  }

  std::unique_ptr<FurrowdProcess> daemon_;
  std::string admin_, operator_, viewer_;
};

}  // namespace furrow::testing
