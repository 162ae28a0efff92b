// The contract log (support/contract_log.h): what the test HTTP client records for the contract
// check, and that concurrent clients write whole lines.
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "server/api_fixture.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

// Points FURROW_CONTRACT_LOG at a fresh directory for one test (ctest sets it for the whole run)
// and restores it afterwards.
class ContractLogTest : public ApiTest {
 protected:
  void SetUp() override {
    ApiTest::SetUp();
    if (HasFatalFailure()) return;
    if (const char* previous = std::getenv("FURROW_CONTRACT_LOG")) previous_ = previous;
    directory_ = daemon_->data_dir() + "/contract-log";
    ::setenv("FURROW_CONTRACT_LOG", directory_.c_str(), 1);
  }
  void TearDown() override {
    if (previous_) {
      ::setenv("FURROW_CONTRACT_LOG", previous_->c_str(), 1);
    } else {
      ::unsetenv("FURROW_CONTRACT_LOG");
    }
  }

  std::vector<json> Lines() {
    std::ifstream in(directory_ + "/responses-" + std::to_string(::getpid()) + ".jsonl");
    std::vector<json> lines;
    for (std::string line; std::getline(in, line);) {
      lines.push_back(json::parse(line, nullptr, false));
      EXPECT_FALSE(lines.back().is_discarded()) << line.substr(0, 200);
    }
    return lines;
  }

  std::string directory_;
  std::optional<std::string> previous_;
};

TEST_F(ContractLogTest, RecordsEachResponseWithItsRequestAndOnlyJsonBodies) {
  Call("GET", "/healthz?probe=1", "");
  Call("GET", "/metrics", viewer_);
  Call("GET", "/v1/nothing", viewer_);
  const std::vector<json> lines = Lines();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], json({{"method", "GET"},
                            {"target", "/healthz?probe=1"},
                            {"status", 200},
                            {"content_type", "application/json"},
                            {"body_bytes", 15},
                            {"body", R"({"status":"ok"})"}}));
  EXPECT_EQ(lines[1].value("content_type", ""), "text/plain");  // without "; version=..."
  EXPECT_GT(lines[1].value("body_bytes", 0), 0);
  EXPECT_FALSE(lines[1].contains("body"));
  EXPECT_EQ(lines[2].value("status", 0), 404);
  EXPECT_EQ(lines[2].value("content_type", ""), "application/problem+json");
  EXPECT_EQ(json::parse(lines[2].value("body", "")).value("status", 0), 404);
}

TEST_F(ContractLogTest, ConcurrentClientsWriteWholeLines) {
  constexpr int kClients = 8, kRequestsEach = 25;
  // Lists that grow to tens of kilobytes, so that interleaved writes would show.
  const std::string name(200, 'n');
  std::vector<std::thread> threads;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&] {
      HttpClient client = daemon_->Client();
      for (int i = 0; i < kRequestsEach; ++i) {
        client.Post("/v1/tokens", json({{"role", "viewer"}, {"name", name}}).dump(),
                    {{"Content-Type", "application/json"}, Bearer(admin_)});
        client.Get("/v1/tokens", {Bearer(admin_)});
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  const std::vector<json> lines = Lines();
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kClients * kRequestsEach * 2));
  for (const json& line : lines) {
    ASSERT_TRUE(line.is_object());
    EXPECT_TRUE(json::accept(line.value("body", ""))) << line.dump().substr(0, 200);
  }
}

TEST_F(ContractLogTest, UnsetWritesNothing) {
  ::unsetenv("FURROW_CONTRACT_LOG");
  Call("GET", "/healthz", "");
  EXPECT_FALSE(std::filesystem::exists(directory_));
}

}  // namespace
}  // namespace furrow::testing
