// furrowd as a whole: persistence across a restart, concurrent writers, metrics and the
// request log.
#include <sstream>
#include <thread>

#include "server/api_fixture.h"
#include "server/log.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

using DaemonTest = ApiTest;

TEST_F(DaemonTest, RestartServesTheSameBytesAndETags) {
  const int64_t field = CreateField(PaperFieldJson());
  const int64_t mission = CreateMission(field);
  const std::vector<std::string> targets = {"/v1/fields/" + std::to_string(field),
                                            "/v1/missions/" + std::to_string(mission), "/v1/fields",
                                            "/v1/missions"};
  std::vector<ClientResponse> before;
  for (const std::string& target : targets) before.push_back(Call("GET", target, viewer_));
  ASSERT_TRUE(daemon_->Restart().ok());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    ClientResponse after = Call("GET", targets[i], viewer_);
    EXPECT_EQ(after.status, 200) << targets[i];
    EXPECT_EQ(after.body, before[i].body) << targets[i];
    EXPECT_EQ(after.Header("ETag"), before[i].Header("ETag")) << targets[i];
  }
}

TEST_F(DaemonTest, EightClientsPostingConcurrentlyLoseNothing) {
  constexpr int kClients = 8, kFieldsEach = 10;
  std::vector<std::vector<int64_t>> ids(kClients);
  std::vector<std::thread> threads;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      HttpClient client = daemon_->Client();  // one kept-alive connection per client
      for (int i = 0; i < kFieldsEach; ++i) {
        json field = json::parse(PaperFieldJson());
        field["name"] = "client-" + std::to_string(c) + "-" + std::to_string(i);
        StatusOr<ClientResponse> created = client.Post(
            "/v1/fields", field.dump(), {{"Content-Type", "application/json"}, Bearer(operator_)});
        if (created.ok() && created->status == 201) {
          ids[c].push_back(json::parse(created->body)["id"].get<int64_t>());
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  std::set<int64_t> all;
  for (const auto& list : ids) {
    EXPECT_EQ(list.size(), static_cast<std::size_t>(kFieldsEach));
    all.insert(list.begin(), list.end());
  }
  EXPECT_EQ(all.size(), static_cast<std::size_t>(kClients * kFieldsEach));
  EXPECT_EQ(Count("fields"), static_cast<std::size_t>(kClients * kFieldsEach));
  for (int c = 0; c < kClients; ++c) {
    const json field = Json(Call("GET", "/v1/fields/" + std::to_string(ids[c][3]), viewer_));
    EXPECT_EQ(field["name"], "client-" + std::to_string(c) + "-3");
  }
}

TEST_F(DaemonTest, MetricsCountRequestsByRouteAndStatus) {
  CreateField(PaperFieldJson());
  Call("GET", "/v1/fields/77", viewer_);
  // A request is counted once its response has been written, so the count may trail the
  // client by a moment: poll.
  const std::string counted_404 = R"(route="/v1/fields/{id}",method="GET",status="404"} 1)";
  const std::string counted_201 =
      R"(furrow_http_requests_total{route="/v1/fields",method="POST",status="201"} 1)";
  ClientResponse metrics;
  for (int attempt = 0; attempt < 100; ++attempt) {
    metrics = Call("GET", "/metrics", viewer_);
    if (metrics.body.find(counted_404) != std::string::npos &&
        metrics.body.find(counted_201) != std::string::npos) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(metrics.status, 200);
  EXPECT_EQ(metrics.Header("Content-Type").rfind("text/plain", 0), 0u);
  const std::string& text = metrics.body;
  EXPECT_NE(text.find(counted_201), std::string::npos) << text;
  EXPECT_NE(text.find(counted_404), std::string::npos);
  EXPECT_NE(
      text.find("furrow_http_request_duration_seconds_bucket{route=\"/v1/fields\",le=\"+Inf\"}"),
      std::string::npos);
  EXPECT_NE(text.find("furrow_telemetry_rows_written_total 0"), std::string::npos);
  EXPECT_NE(text.find("furrow_telemetry_busy_retries_total 0"), std::string::npos);
  EXPECT_NE(text.find("furrow_database_size_bytes "), std::string::npos);
  ExpectProblem(Call("GET", "/metrics", ""), 401);
}

// Made-up methods (any token parses as one) share the "other" series, and their log lines stay
// short: a client without a token cannot grow the daemon's memory or its /metrics.
TEST_F(DaemonTest, MadeUpMethodsKeepMetricsAndLogLinesBounded) {
  HttpClient client = daemon_->Client();
  int sent = 0;
  auto send_made_up = [&](int count) {
    for (int i = 0; i < count; ++i, ++sent) {
      const std::string method = "X" + std::to_string(sent) + std::string(2000, 'Q');
      StatusOr<ClientResponse> response =
          client.Request(method, i % 2 == 0 ? "/v1/fields" : "/no/such/path");
      ASSERT_TRUE(response.ok()) << response.status().ToString();
      EXPECT_GE(response->status, 400);
    }
  };
  // The requests counted under method "other", over all its series.
  auto others = [](const std::string& text) {
    int64_t count = 0;
    for (std::size_t at = text.find("method=\"other\""); at != std::string::npos;
         at = text.find("method=\"other\"", at + 1)) {
      count += std::stoll(text.substr(text.find("} ", at) + 2));
    }
    return count;
  };
  // /metrics once every made-up request has been counted (counts trail the responses).
  auto metrics_after = [&](int requests) {
    ClientResponse metrics;
    for (int attempt = 0; attempt < 200; ++attempt) {
      metrics = Call("GET", "/metrics", viewer_);
      if (others(metrics.body) == requests) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_EQ(others(metrics.body), requests) << metrics.body.substr(0, 4000);
    return metrics.body;
  };
  // The series lines, but those of /metrics itself: the scrapes add them as they go.
  auto series = [](const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("furrow_", 0) == 0 && line.find("route=\"/metrics\"") == std::string::npos) {
        lines.push_back(line);
      }
    }
    return lines;
  };
  auto bytes = [](const std::vector<std::string>& lines) {
    std::size_t total = 0;
    for (const std::string& line : lines) total += line.size();
    return total;
  };
  send_made_up(10);
  const std::vector<std::string> before = series(metrics_after(10));
  send_made_up(300);
  const std::string after_text = metrics_after(310);
  const std::vector<std::string> after = series(after_text);
  EXPECT_EQ(after.size(), before.size());
  // Only the counters' digits (and the latency sums) may grow.
  EXPECT_LT(bytes(after), bytes(before) + 100);
  EXPECT_EQ(after_text.find("QQQQ"), std::string::npos);

  ASSERT_TRUE(daemon_->WaitForLogEvent("request", 10, 310));
  std::size_t made_up_lines = 0;
  for (const json& line : daemon_->LogEvents("request")) {
    const std::string method = line.value("method", "");
    if (method.rfind("X", 0) != 0) continue;
    ++made_up_lines;
    EXPECT_LE(method.size(), server::kMaxLogStringBytes + 40) << method;
    EXPECT_NE(method.find(server::kLogTruncationMarker), std::string::npos) << method;
  }
  EXPECT_EQ(made_up_lines, 310u);
}

TEST_F(DaemonTest, EveryRequestIsLoggedAsOneJsonLine) {
  CreateField(PaperFieldJson());
  Call("GET", "/v1/fields/1", viewer_);
  // Two token POSTs of the fixture, the field, the read.
  ASSERT_TRUE(daemon_->WaitForLogEvent("request", 5, 4));
  bool seen = false;
  for (const json& line : daemon_->LogEvents("request")) {
    EXPECT_TRUE(line.contains("method") && line.contains("route") && line.contains("status") &&
                line.contains("duration_ms"))
        << line.dump();
    if (line["route"] == "/v1/fields/{id}" && line["status"] == 200) seen = true;
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(daemon_->StderrText().find(viewer_), std::string::npos) << "token in the log";
}

TEST_F(DaemonTest, SigtermExitsCleanly) {
  StatusOr<int> code = daemon_->Stop();
  ASSERT_TRUE(code.ok());
  EXPECT_EQ(*code, 0);
}

}  // namespace
}  // namespace furrow::testing
