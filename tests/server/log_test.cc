// furrowd's JSON-lines log (server/log.h).
#include "server/log.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace furrow::server {
namespace {

class Capture {
 public:
  Logger::Sink sink() {
    return [this](std::string_view line) { lines_.emplace_back(line); };
  }
  std::vector<std::string> lines_;  // the logger serialises calls to the sink
};

class FixedHandler : public api::HttpHandler {
 public:
  api::HttpResponse Handle(const api::HttpRequest&) override {
    api::HttpResponse response;
    response.status = 503;
    response.route = "/v1/fields/{id}";
    return response;
  }
  void Observe(const api::HttpRequest&, const api::HttpResponse&, double) override { ++observed; }
  int observed = 0;
};

TEST(LogTest, LinesAreJsonObjectsWithTimestampLevelAndEvent) {
  Capture capture;
  Logger logger(LogLevel::kInfo, capture.sink());
  logger.Log(LogLevel::kInfo, "listening", {{"address", "127.0.0.1:8080"}});
  logger.Log(LogLevel::kDebug, "dropped");
  ASSERT_EQ(capture.lines_.size(), 1u);
  const std::string& line = capture.lines_[0];
  ASSERT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);
  const auto json = nlohmann::json::parse(line);
  EXPECT_EQ(json["event"], "listening");
  EXPECT_EQ(json["level"], "info");
  EXPECT_EQ(json["address"], "127.0.0.1:8080");
  const std::string ts = json["ts"];
  ASSERT_EQ(ts.size(), 24u) << ts;  // 2024-05-01T12:00:00.123Z
  EXPECT_EQ(ts[10], 'T');
  EXPECT_EQ(ts.back(), 'Z');
}

TEST(LogTest, LifecycleEventsIgnoreTheLevel) {
  Capture capture;
  Logger logger(LogLevel::kError, capture.sink());
  logger.Log(LogLevel::kWarn, "dropped");
  logger.Lifecycle("listening", {{"address", "127.0.0.1:1"}});
  ASSERT_EQ(capture.lines_.size(), 1u);
  const auto json = nlohmann::json::parse(capture.lines_[0]);
  EXPECT_EQ(json["event"], "listening");
  EXPECT_EQ(json["level"], "info");
}

TEST(LogTest, FormatsIsoUtc) {
  EXPECT_EQ(FormatIsoUtc(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(FormatIsoUtc(1714564800123), "2024-05-01T12:00:00.123Z");
}

TEST(LogTest, EscapesHostileTextAndKeepsOneLine) {
  Capture capture;
  Logger logger(LogLevel::kDebug, capture.sink());
  logger.Log(LogLevel::kWarn, "odd", {{"target", std::string("/a\"b\nc\xff", 7)}});
  ASSERT_EQ(capture.lines_.size(), 1u);
  EXPECT_EQ(capture.lines_[0].find('\n'), capture.lines_[0].size() - 1);
  EXPECT_TRUE(nlohmann::json::accept(capture.lines_[0]));
}

TEST(LogTest, LongStringsAndArraysAreCutWithAMarker) {
  Capture capture;
  Logger logger(LogLevel::kInfo, capture.sink());
  const std::string long_text(15 * 1024, 'G');
  // A two-byte character straddling the cut is dropped whole, not split.
  const std::string accented = std::string(kMaxLogStringBytes - 1, 'a') + "\u00e9" + "tail";
  nlohmann::json many = nlohmann::json::array();
  for (std::size_t i = 0; i < 3 * kMaxLogArrayItems; ++i) many.push_back(long_text);
  logger.Log(LogLevel::kInfo, "odd",
             {{"method", long_text},
              {"accented", accented},
              {"nested", {{"partitions", many}}},
              {"short", "GET"}});
  ASSERT_EQ(capture.lines_.size(), 1u);
  const auto json = nlohmann::json::parse(capture.lines_[0]);
  const std::string marker = std::string(kLogTruncationMarker) + "15360 bytes]";
  EXPECT_EQ(json["method"], std::string(kMaxLogStringBytes, 'G') + marker);
  EXPECT_EQ(json["accented"], std::string(kMaxLogStringBytes - 1, 'a') +
                                  std::string(kLogTruncationMarker) +
                                  std::to_string(accented.size()) + " bytes]");
  const nlohmann::json& partitions = json["nested"]["partitions"];
  ASSERT_EQ(partitions.size(), kMaxLogArrayItems + 1);
  EXPECT_EQ(partitions[0], std::string(kMaxLogStringBytes, 'G') + marker);
  EXPECT_EQ(partitions.back(), "[truncated: " + std::to_string(many.size()) + " items]");
  EXPECT_EQ(json["short"], "GET");
  // The whole line stays small whatever the peer sent.
  EXPECT_LT(capture.lines_[0].size(), (kMaxLogArrayItems + 4) * (kMaxLogStringBytes + 64));
}

TEST(LogTest, RequestLogWritesOneLinePerRequestAndForwards) {
  Capture capture;
  Logger logger(LogLevel::kInfo, capture.sink());
  FixedHandler inner;
  RequestLog log(&inner, &logger);
  api::HttpRequest request;
  request.method = "GET";
  request.target = "/v1/fields/7?x=1";
  request.peer = "127.0.0.1:5000";
  const api::HttpResponse response = log.Handle(request);
  log.Observe(request, response, 0.0123456);
  api::HttpResponse unrouted;
  unrouted.status = 404;
  log.Observe(request, unrouted, 0.001);
  EXPECT_EQ(inner.observed, 2);
  ASSERT_EQ(capture.lines_.size(), 2u);
  const auto first = nlohmann::json::parse(capture.lines_[0]);
  EXPECT_EQ(first["event"], "request");
  EXPECT_EQ(first["level"], "error");  // 5xx
  EXPECT_EQ(first["method"], "GET");
  EXPECT_EQ(first["route"], "/v1/fields/{id}");
  EXPECT_EQ(first["status"], 503);
  EXPECT_NEAR(first["duration_ms"].get<double>(), 12.346, 1e-9);
  EXPECT_EQ(first["peer"], "127.0.0.1:5000");
  const auto second = nlohmann::json::parse(capture.lines_[1]);
  EXPECT_EQ(second["route"], "/v1/fields/7");  // the path when no route matched
  EXPECT_EQ(second["level"], "info");
}

TEST(LogTest, ConcurrentLinesNeverInterleave) {
  Capture capture;
  Logger logger(LogLevel::kInfo, capture.sink());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&logger, t] {
      for (int i = 0; i < 200; ++i) logger.Log(LogLevel::kInfo, "tick", {{"t", t}, {"i", i}});
    });
  }
  for (auto& thread : threads) thread.join();
  ASSERT_EQ(capture.lines_.size(), 800u);
  for (const auto& line : capture.lines_) EXPECT_TRUE(nlohmann::json::accept(line));
}

TEST(LogTest, ParsesLevels) {
  EXPECT_EQ(ParseLogLevel("warn"), LogLevel::kWarn);
  EXPECT_EQ(ParseLogLevel("verbose"), std::nullopt);
}

}  // namespace
}  // namespace furrow::server
