// Heavy requests (planning, reports, mission renders) against a real furrowd: they run on the
// worker pool, so /healthz and light reads answer while they run; the pool's queue limit
// answers 503 and the per-token limit 429, both with Retry-After; a client that goes away
// cancels its plan (nothing is stored); the planner's budget refuses a turning radius far
// beyond the field at once. No wall-clock limits here: tests/bench/heavy_bench.sh measures.
#include <gtest/gtest.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/api_fixture.h"
#include "server/http_server.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

// A 400 m square with a grid of 64 small obstacles: planning it at 0.3 m swaths takes seconds
// (hundreds of cells, each a cancellation point), far longer than the requests around it.
std::string SlowFieldJson() {
  json obstacles = json::array();
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      const double x = 20 + 47.0 * i, y = 20 + 47.0 * j;
      obstacles.push_back({{x, y}, {x + 4, y}, {x + 4, y + 3}, {x, y + 3}});
    }
  }
  return json{{"name", "slow"},
              {"boundary", {{0, 0}, {400, 0}, {400, 400}, {0, 400}}},
              {"obstacles", obstacles}}
      .dump();
}

std::string HeavyPlanRequest(int64_t field_id, const std::string& token) {
  const std::string body = json{{"field_id", field_id}, {"order", "paper"}}.dump();
  return "POST /v1/missions HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + token +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\n\r\n" + body;
}

FurrowdOptions WithArgs(std::vector<std::string> args) {
  FurrowdOptions options;
  options.args = std::move(args);
  return options;
}

class HeavyRequestsTest : public ApiTest {
 protected:
  // Two I/O threads, so that two synchronous plans would be enough to stall the daemon.
  FurrowdOptions Options() const override {
    return WithArgs({"--threads", "2", "--worker-threads", "1", "--heavy-queue", "8",
                     "--heavy-per-token", "8"});
  }

  // Sends a heavy plan on a connection of its own and leaves it waiting for the answer.
  std::unique_ptr<HttpClient> StartPlan(int64_t field_id, const std::string& token) {
    auto client = std::make_unique<HttpClient>(daemon_->Client());
    EXPECT_TRUE(client->Connect().ok());
    EXPECT_TRUE(client->SendRaw(HeavyPlanRequest(field_id, token)).ok());
    return client;
  }

  // Waits until /metrics shows the worker pool with `running` and `waiting` heavy requests.
  void WaitForPool(int running, int waiting) {
    const std::string want = "furrow_heavy_requests{state=\"running\"} " + std::to_string(running) +
                             "\nfurrow_heavy_requests{state=\"waiting\"} " +
                             std::to_string(waiting) + "\n";
    std::string body;
    for (int attempt = 0; attempt < 1000; ++attempt) {
      body = Call("GET", "/metrics", viewer_).body;
      if (body.find(want) != std::string::npos) return;
    }
    FAIL() << "the pool never had " << running << " running and " << waiting << " waiting:\n"
           << body.substr(body.find("furrow_heavy_requests"));
  }

  void ExpectBusyProblem(const ClientResponse& response, int status) {
    EXPECT_EQ(response.status, status) << response.body;
    EXPECT_EQ(response.Header("Content-Type"), "application/problem+json");
    EXPECT_EQ(response.Header("Retry-After"), std::to_string(server::kHeavyRetryAfterS));
  }
};

TEST_F(HeavyRequestsTest, HealthzAndLightReadsAnswerWhileHeavyPlansRun) {
  const int64_t field = CreateField(SlowFieldJson());
  std::vector<std::unique_ptr<HttpClient>> plans;
  for (int i = 0; i < 4; ++i) plans.push_back(StartPlan(field, operator_));
  ClientResponse health = Call("GET", "/healthz", "");
  EXPECT_EQ(health.status, 200);
  ClientResponse read = Call("GET", "/v1/fields/" + std::to_string(field), viewer_);
  EXPECT_EQ(read.status, 200);
  // Both answered while every plan was still in progress: none has a byte of its answer.
  for (auto& plan : plans) EXPECT_EQ(plan->ReadUntilClose(0), "");
}

class HeavyQueueTest : public HeavyRequestsTest {
 protected:
  FurrowdOptions Options() const override {
    return WithArgs({"--worker-threads", "1", "--heavy-queue", "1", "--heavy-per-token", "2"});
  }

  // Fills the worker and the queue with two plans of operator_ (at its share of 2) on `field`
  // (a slow one); the clients must stay open while the test runs.
  std::vector<std::unique_ptr<HttpClient>> FillPool(int64_t field) {
    std::vector<std::unique_ptr<HttpClient>> plans;
    plans.push_back(StartPlan(field, operator_));  // runs
    plans.push_back(StartPlan(field, operator_));  // waits
    WaitForPool(1, 1);
    return plans;
  }
};

TEST_F(HeavyQueueTest, AFullQueueAnswers503WithRetryAfter) {
  const std::string second_operator = NewToken("operator");
  const int64_t field = CreateField(SlowFieldJson());
  const auto plans = FillPool(field);  // the worker and the queue are full
  ClientResponse refused =
      Call("POST", "/v1/missions", second_operator, json{{"field_id", field}}.dump());
  ExpectBusyProblem(refused, 503);
  EXPECT_NE(Json(refused).value("detail", "").find("busy"), std::string::npos) << refused.body;
  ExpectStillServing();
}

TEST_F(HeavyQueueTest, ATokenOverItsShareAnswers429WithRetryAfter) {
  const int64_t field = CreateField(SlowFieldJson());
  const auto plans = FillPool(field);  // the worker and the queue are full
  ClientResponse refused =
      Call("POST", "/v1/missions", operator_, json{{"field_id", field}}.dump());
  ExpectBusyProblem(refused, 429);
  EXPECT_NE(Json(refused).value("detail", "").find("this token already has 2 heavy requests"),
            std::string::npos)
      << refused.body;
  // Light requests of the same token are not limited.
  EXPECT_EQ(Call("GET", "/v1/fields/" + std::to_string(field), operator_).status, 200);
}

// A mission's stored JSON is answered as it is (light) while its GeoJSON and CSV renders are
// heavy: with the worker and the queue full, the JSON read is served and the render refused.
// The stored mission JSON (?path=none) is a copy; the path samples rebuilt for the full JSON,
// the GeoJSON and the CSV are renders.
TEST_F(HeavyQueueTest, AMissionsStoredJsonIsLightAndItsRendersAreHeavy) {
  const int64_t small = CreateField(R"({"name":"plot","boundary":[[0,0],[12,0],[12,6],[0,6]]})");
  const std::string mission = "/v1/missions/" + std::to_string(CreateMission(small));
  const std::string second_viewer = NewToken("viewer");
  const int64_t field = CreateField(SlowFieldJson());
  const auto plans = FillPool(field);  // the worker and the queue are full
  EXPECT_EQ(Call("GET", mission + "?path=none", second_viewer).status, 200);
  ExpectBusyProblem(Call("GET", mission, second_viewer), 503);
  for (const char* media : {"application/geo+json", "text/csv"}) {
    ExpectBusyProblem(Call("GET", mission, second_viewer, "", {{"Accept", media}}), 503);
  }
}

// Field JSON is read on the I/O thread; a field file (here ISOXML) goes to the worker pool, so
// with the worker and the queue full it is refused before its body is read.
TEST_F(HeavyQueueTest, AFieldFileIsHeavyAndFieldJsonIsLight) {
  const std::string second_operator = NewToken("operator");
  const int64_t field = CreateField(SlowFieldJson());
  const auto plans = FillPool(field);  // the worker and the queue are full
  EXPECT_EQ(Call("POST", "/v1/fields", second_operator,
                 R"({"name":"plot","boundary":[[0,0],[12,0],[12,6],[0,6]]})")
                .status,
            201);
  ExpectBusyProblem(Call("POST", "/v1/fields", second_operator, "<ISO11783_TaskData/>",
                         {{"Content-Type", "application/xml"}}),
                    503);
}

class HeavyCancelTest : public HeavyRequestsTest {
 protected:
  FurrowdOptions Options() const override {
    return WithArgs({"--worker-threads", "1", "--heavy-per-token", "1"});
  }
};

TEST_F(HeavyCancelTest, AClientThatGoesAwayCancelsItsPlanAndNothingIsStored) {
  const int64_t field = CreateField(SlowFieldJson());
  auto plan = StartPlan(field, operator_);
  WaitForPool(1, 0);  // the plan is on the worker
  plan->Close();
  // The request's log line comes once the planner has returned; it says 499.
  auto cancelled = [&] {
    for (const json& event : daemon_->LogEvents("request")) {
      if (event.value("route", "") == "/v1/missions" && event.value("status", 0) == 499) {
        return true;
      }
    }
    return false;
  };
  for (int i = 0; i < 600 && !cancelled(); ++i) {
    daemon_->WaitForLogEvent("request", 0.1, daemon_->LogEvents("request").size() + 1);
  }
  ASSERT_TRUE(cancelled()) << daemon_->StderrText();
  // The plan stopped: had it run on, the mission would be stored.
  EXPECT_EQ(Count("missions"), 0u);
  // The request is counted once logged (Observe() logs first).
  const std::string counted =
      R"(furrow_http_requests_total{route="/v1/missions",method="POST",status="499"} 1)";
  std::string metrics;
  for (int i = 0; i < 100 && metrics.find(counted) == std::string::npos; ++i) {
    metrics = Call("GET", "/metrics", viewer_).body;
  }
  EXPECT_NE(metrics.find(counted), std::string::npos) << metrics.substr(0, 2000);
  // The worker is free again: the next plan of the paper's field is answered.
  EXPECT_GT(CreateMission(CreateField(PaperFieldJson())), 0);
}

TEST_F(HeavyRequestsTest, ATurningRadiusFarBeyondTheFieldIsRefusedByTheBudget) {
  const int64_t field = CreateField(PaperFieldJson());
  ExpectProblem(Call("POST", "/v1/missions", operator_,
                     json{{"field_id", field}, {"min_turn_radius_m", 10000}}.dump()),
                422, "", "headland coverage needs");
  EXPECT_EQ(Count("missions"), 0u);
}

}  // namespace
}  // namespace furrow::testing
