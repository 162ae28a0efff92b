// Slow and hostile clients against a real furrowd: 500 idle connections, slowloris headers,
// oversized headers, pipelined garbage, half-open and never-reading clients, and the connection
// limit. Each hostile client must get its documented answer or close, while a well-behaved
// client running at the same time gets every answer right, each within its per-request timeout.
// Latency is measured by tests/bench/hostile_bench.sh, never asserted here.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "server/api_fixture.h"
#include "server/http_server.h"
#include "support/dds_domain.h"
#include "support/timeout_scale.h"

namespace furrow::testing {
namespace {

constexpr double kHeaderTimeout_s = 2;
constexpr double kWriteTimeout_s = 2;  // furrowd's --body-timeout-s also bounds each write
constexpr int kIdleConnections = 500;
constexpr int kSlowlorisClients = 50;
constexpr int kPipelinedMissions = 200;  // 200 x 260 KB: more than loopback's socket buffers
constexpr int kPoliteRequests = 200;
constexpr double kHostileMin_s = 8;  // four header timeouts

std::string HealthzRequest() {
  return "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
}

int CountOccurrences(const std::string& text, const std::string& part) {
  int count = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++count;
  return count;
}

void Sleep(double seconds) {
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

// Failures seen on helper threads, reported by the test thread.
class Findings {
 public:
  void Add(const std::string& what) {
    std::lock_guard<std::mutex> lock(mu_);
    if (list_.size() < 20) list_.push_back(what);
    ++count_;
  }
  int count() const {
    std::lock_guard<std::mutex> lock(mu_);
    return count_;
  }
  std::string Text() const {
    std::lock_guard<std::mutex> lock(mu_);
    std::string text;
    for (const std::string& item : list_) text += "  " + item + "\n";
    return text;
  }

 private:
  mutable std::mutex mu_;
  std::vector<std::string> list_;
  int count_ = 0;
};

// True when the server closed `client`'s connection without sending a byte (so far).
bool ClosedWithoutAnswer(HttpClient& client, double timeout_s, std::string* received) {
  *received = client.ReadUntilClose(timeout_s);
  return client.WaitForClose(0) && received->empty();
}

class HostileClientsTest : public ApiTest {
 protected:
  FurrowdOptions Options() const override {
    FurrowdOptions options;
    // All the clients share 127.0.0.1: the per-address limit must not be what refuses them.
    options.args = {"--header-timeout-s",
                    std::to_string(kHeaderTimeout_s),
                    "--body-timeout-s",
                    std::to_string(kWriteTimeout_s),
                    "--max-connections-per-address",
                    "1024",
                    "--domain",
                    std::to_string(TestDdsDomain())};
    return options;
  }

  void SetUp() override {
    ApiTest::SetUp();
    field_id_ = CreateField(PaperFieldJson());
    mission_id_ = CreateMission(field_id_);
    ClientResponse mission = Call("GET", MissionPath(), viewer_);
    ASSERT_EQ(mission.status, 200);
    mission_json_ = mission.body;
  }

  std::string MissionPath() const { return "/v1/missions/" + std::to_string(mission_id_); }

  // kPoliteRequests of every kind, one after the other on one kept-alive connection; each answer
  // is checked. Returns the number of requests answered correctly.
  int WellBehaved(Findings& findings) {
    HttpClient client = daemon_->Client(10);  // the per-request bound
    const HeaderList viewer = {Bearer(viewer_)};
    const HeaderList writer = {Bearer(operator_), {"Content-Type", "application/json"}};
    const std::string field_path = "/v1/fields/" + std::to_string(field_id_);
    int answered = 0;
    for (int i = 0; i < kPoliteRequests; ++i) {
      int expected = 200;
      std::string expected_body;
      StatusOr<ClientResponse> response = [&] {
        switch (i % 4) {
          case 0:
            expected_body = mission_json_;
            return client.Get(MissionPath(), viewer);
          case 1:
            return client.Get(field_path, viewer);
          case 2:
            expected = 201;
            return client.Post("/v1/fields", PaperFieldJson(), writer);
          default:
            expected_body = R"({"status":"ok"})";
            return client.Get("/healthz");
        }
      }();
      if (!response.ok()) {
        findings.Add("well-behaved request " + std::to_string(i) + ": " +
                     response.status().ToString());
      } else if (response->status != expected ||
                 (!expected_body.empty() && response->body != expected_body)) {
        findings.Add("well-behaved request " + std::to_string(i) + ": status " +
                     std::to_string(response->status) + " " + response->body.substr(0, 200));
      } else {
        ++answered;
      }
    }
    return answered;
  }

  int64_t field_id_ = 0;
  int64_t mission_id_ = 0;
  std::string mission_json_;
};

// Keeps kIdleConnections open that never send a byte; the server closes each at the header
// timeout (no answer) and it is opened again. Returns how many the server closed.
int HoldIdleConnections(uint16_t port, const std::atomic<bool>& stop, Findings& findings) {
  std::vector<HttpClient> idle;
  for (int i = 0; i < kIdleConnections; ++i) idle.emplace_back(port, 10);
  int closed_by_server = 0;
  while (!stop) {
    for (HttpClient& client : idle) {
      if (client.connected()) {
        if (client.WaitForClose(0)) ++closed_by_server;
        continue;
      }
      if (Status status = client.Connect(); !status.ok())
        findings.Add("idle: " + status.ToString());
    }
    Sleep(0.1);
  }
  return closed_by_server;
}

// kSlowlorisClients send a request header a byte per 0.1 s per client, never finishing it; each
// must be closed without an answer (at the header timeout), then starts again.
int Slowloris(uint16_t port, const std::atomic<bool>& stop, Findings& findings) {
  const std::string start = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
  std::vector<HttpClient> clients;
  for (int i = 0; i < kSlowlorisClients; ++i) clients.emplace_back(port, 10);
  int cut = 0;
  while (!stop) {
    for (HttpClient& client : clients) {
      if (!client.connected()) {
        if (Status status = client.Connect(); !status.ok() || !client.SendRaw(start).ok()) {
          findings.Add("slowloris: cannot connect: " + status.ToString());
        }
        continue;
      }
      std::string received = client.ReadUntilClose(0);
      const bool closed = client.WaitForClose(0);
      if (!received.empty()) findings.Add("slowloris got an answer: " + received.substr(0, 100));
      if (closed) {
        ++cut;
      } else if (!client.SendRaw("a").ok() && client.WaitForClose(1)) {
        ++cut;  // closed between the check and the send
      }
    }
    Sleep(0.1);
  }
  return cut;
}

// Connections that each send a 64 KiB header: 431 problem+json with Connection: close, then the
// server closes the connection.
int OversizedHeaders(uint16_t port, const std::atomic<bool>& stop, Findings& findings) {
  const std::string request =
      "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + std::string(64 * 1024, 'a') +
      "\r\n\r\n";
  int answered = 0;
  while (!stop) {
    HttpClient client(port, 10);
    if (Status status = client.Connect(); !status.ok()) {
      findings.Add("oversized: " + status.ToString());
      continue;
    }
    // The server stops reading at its 16 KiB limit: the rest of the send may fail.
    (void)client.SendRaw(request);
    StatusOr<ClientResponse> response = client.ReadResponse();
    if (!response.ok()) {
      findings.Add("oversized: " + response.status().ToString());
    } else if (response->status != 431 ||
               response->Header("Content-Type") != "application/problem+json" ||
               response->Header("Connection") != "close") {
      findings.Add("oversized: status " + std::to_string(response->status));
    } else if (!client.WaitForClose(5)) {
      findings.Add("oversized: the connection stayed open after the 431");
    } else {
      ++answered;
    }
    Sleep(0.05);
  }
  return answered;
}

// Two valid requests and garbage in one send: both requests are answered, the garbage gets 400
// with Connection: close, the request after it is not served and the connection closes.
int PipelinedGarbage(uint16_t port, const std::string& viewer_token, int64_t field_id,
                     const std::atomic<bool>& stop, Findings& findings) {
  const std::string bytes = HealthzRequest() + "GET /v1/fields/" + std::to_string(field_id) +
                            " HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " +
                            viewer_token + "\r\n\r\n" + "\x01\x02 garbage\r\n\r\n" +
                            HealthzRequest();
  int answered = 0;
  while (!stop) {
    HttpClient client(port, 10);
    if (Status status = client.Connect(); !status.ok() || !client.SendRaw(bytes).ok()) {
      findings.Add("garbage: cannot send");
      continue;
    }
    StatusOr<ClientResponse> health = client.ReadResponse();
    StatusOr<ClientResponse> field = client.ReadResponse();
    StatusOr<ClientResponse> rejected = client.ReadResponse();
    std::string after;
    if (!health.ok() || health->status != 200 || !field.ok() || field->status != 200) {
      findings.Add("garbage: a request before the garbage was not answered 200");
    } else if (!rejected.ok() || rejected->status != 400 ||
               rejected->Header("Content-Type") != "application/problem+json" ||
               rejected->Header("Connection") != "close") {
      findings.Add("garbage: no 400 problem+json with Connection: close");
    } else if (!ClosedWithoutAnswer(client, 5, &after)) {
      findings.Add("garbage: the connection went on after the 400: " + after.substr(0, 100));
    } else {
      ++answered;
    }
    Sleep(0.05);
  }
  return answered;
}

// Half-open connections: a request then the client's FIN gets its answer and the close; a
// partial header then the FIN is closed without an answer.
int HalfOpen(uint16_t port, const std::atomic<bool>& stop, Findings& findings) {
  int rounds = 0;
  while (!stop) {
    HttpClient whole(port, 10);
    if (!whole.Connect().ok() || !whole.SendRaw(HealthzRequest()).ok() ||
        !whole.ShutdownSend().ok()) {
      findings.Add("half-open: cannot send");
      continue;
    }
    StatusOr<ClientResponse> response = whole.ReadResponse();
    if (!response.ok() || response->status != 200) {
      findings.Add("half-open: a whole request before the FIN was not answered 200");
    } else if (!whole.WaitForClose(5)) {
      findings.Add("half-open: the connection stayed open after the client's FIN");
    }
    HttpClient partial(port, 10);
    std::string received;
    if (!partial.Connect().ok() || !partial.SendRaw("GET /healthz HTTP/1.1\r\nHo").ok() ||
        !partial.ShutdownSend().ok()) {
      findings.Add("half-open: cannot send a partial header");
    } else if (!ClosedWithoutAnswer(partial, 5, &received)) {
      findings.Add("half-open: a partial header got " + received.substr(0, 100));
    }
    ++rounds;
    Sleep(0.05);
  }
  return rounds;
}

// A client that pipelines kPipelinedMissions mission reads and never reads a byte. Its socket
// buffers fill, the server's write misses the write timeout and the connection is closed.
struct NeverReader {
  HttpClient client;
  std::chrono::steady_clock::time_point sent;
};

TEST_F(HostileClientsTest, WellBehavedClientIsAnsweredWhileHostileClientsGetTheirAnswers) {
  const uint16_t port = daemon_->port();
  std::atomic<bool> stop{false};
  Findings hostile, polite;
  int idle_closed = 0, slowloris_cut = 0, oversized = 0, garbage = 0, half_open = 0;
  std::vector<std::thread> threads;
  threads.emplace_back([&] { idle_closed = HoldIdleConnections(port, stop, hostile); });
  threads.emplace_back([&] { slowloris_cut = Slowloris(port, stop, hostile); });
  threads.emplace_back([&] { oversized = OversizedHeaders(port, stop, hostile); });
  threads.emplace_back(
      [&] { garbage = PipelinedGarbage(port, viewer_, field_id_, stop, hostile); });
  threads.emplace_back([&] { half_open = HalfOpen(port, stop, hostile); });
  std::vector<NeverReader> never_readers;
  threads.emplace_back([&] {
    std::string requests;
    for (int i = 0; i < kPipelinedMissions; ++i) {
      requests += "GET " + MissionPath() +
                  " HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + viewer_ + "\r\n\r\n";
    }
    while (!stop) {
      NeverReader reader{daemon_->Client(30), std::chrono::steady_clock::now()};
      if (!reader.client.Connect().ok() || !reader.client.SendRaw(requests).ok()) {
        hostile.Add("never-reading: cannot send");
      }
      never_readers.push_back(std::move(reader));
      Sleep(0.5);
    }
  });
  Sleep(1);  // the hostile clients are connected
  const auto start = std::chrono::steady_clock::now();
  const int answered = WellBehaved(polite);
  const double polite_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (polite_s < kHostileMin_s) Sleep(kHostileMin_s - polite_s);
  stop = true;
  for (std::thread& thread : threads) thread.join();

  EXPECT_EQ(polite.count(), 0) << polite.Text();
  EXPECT_EQ(answered, kPoliteRequests);
  EXPECT_EQ(hostile.count(), 0) << hostile.Text();
  EXPECT_GE(idle_closed, kIdleConnections) << "silent connections closed at the header timeout";
  EXPECT_GE(slowloris_cut, kSlowlorisClients) << "slowloris clients cut at the header timeout";
  EXPECT_GT(oversized, 0);
  EXPECT_GT(garbage, 0);
  EXPECT_GT(half_open, 0);

  // Each never-reading client must have been closed by the write timeout: reading now gets the
  // responses that fit in the socket buffers, then the close, never all of them.
  ASSERT_FALSE(never_readers.empty());
  for (NeverReader& reader : never_readers) {
    const double waited_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - reader.sent).count();
    const double margin_s = ScaledTimeout(kWriteTimeout_s + 3);
    if (waited_s < margin_s) Sleep(margin_s - waited_s);
    const std::string received = reader.client.ReadUntilClose(20);
    const int responses = CountOccurrences(received, "HTTP/1.1 200 OK\r\n");
    EXPECT_GT(responses, 0);
    ASSERT_LT(responses, kPipelinedMissions) << "a never-reading client was not cut";
  }

  // And afterwards everything is back to normal.
  ExpectStillServing();
}

TEST_F(HostileClientsTest, HeadersSentAByteAtATimeAreCutAtTheHeaderTimeoutWithoutAnswer) {
  HttpClient slow = daemon_->Client();
  ASSERT_TRUE(slow.Connect().ok());
  ASSERT_TRUE(slow.SendRaw("GET /healthz HTTP/1.1\r\n").ok());
  const auto start = std::chrono::steady_clock::now();
  bool closed = false;
  // Far longer than the timeout if the server never cut it: a byte per 0.2 s for 20 s.
  for (int i = 0; i < 100 && !closed; ++i) {
    const std::string received = slow.ReadUntilClose(0);
    ASSERT_TRUE(received.empty()) << received;
    closed = !slow.SendRaw("a").ok() || slow.WaitForClose(0.2);
  }
  EXPECT_TRUE(closed);
  const double after_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(after_s, kHeaderTimeout_s - 0.5) << "cut before the header timeout";
  ExpectStillServing();
}

TEST_F(HostileClientsTest, ClientThatNeverReadsIsClosedByTheWriteTimeout) {
  HttpClient reader = daemon_->Client(30);
  ASSERT_TRUE(reader.Connect().ok());
  std::string requests;
  for (int i = 0; i < kPipelinedMissions; ++i) {
    requests += "GET " + MissionPath() + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " +
                viewer_ + "\r\n\r\n";
  }
  ASSERT_TRUE(reader.SendRaw(requests).ok());
  Sleep(ScaledTimeout(kWriteTimeout_s + 3));
  const std::string received = reader.ReadUntilClose(20);
  const int responses = CountOccurrences(received, "HTTP/1.1 200 OK\r\n");
  EXPECT_GT(responses, 0);
  EXPECT_LT(responses, kPipelinedMissions);
  ExpectStillServing();
}

// furrowd with a small --max-connections: every connection counts, idle or not; the one beyond
// gets 503 problem+json with Retry-After and is closed; a slot freed is taken again.
class ConnectionLimitTest : public ApiTest {
 protected:
  static constexpr int kLimit = 20;
  FurrowdOptions Options() const override {
    FurrowdOptions options;
    // Long header timeout: the idle connections must stay for the whole test.
    options.args = {"--max-connections", std::to_string(kLimit),         "--header-timeout-s", "60",
                    "--domain",          std::to_string(TestDdsDomain())};
    return options;
  }
};

TEST_F(ConnectionLimitTest, ConnectionBeyondTheLimitGets503AndIsClosed) {
  // Connections that stay open after one answer (kept alive, then idle) up to the limit; the
  // first one refused is the one beyond it.
  std::vector<HttpClient> open;
  std::optional<ClientResponse> refused;
  HttpClient extra = daemon_->Client();
  for (int i = 0; i <= kLimit; ++i) {
    HttpClient client = daemon_->Client();
    StatusOr<ClientResponse> response = client.Get("/healthz");
    ASSERT_TRUE(response.ok()) << i << ": " << response.status().ToString();
    if (response->status != 200) {
      refused = std::move(response).value();
      extra = std::move(client);
      break;
    }
    open.push_back(std::move(client));
  }
  EXPECT_EQ(open.size(), static_cast<size_t>(kLimit));
  ASSERT_TRUE(refused.has_value()) << "no connection was refused";
  EXPECT_EQ(refused->status, 503);
  EXPECT_EQ(refused->Header("Content-Type"), "application/problem+json");
  EXPECT_EQ(refused->Header("Retry-After"), "1");
  EXPECT_EQ(refused->Header("Connection"), "close");
  nlohmann::json problem = nlohmann::json::parse(refused->body, nullptr, false);
  EXPECT_EQ(problem.value("status", 0), 503);
  EXPECT_NE(problem.value("detail", "").find("at most 20 connections"), std::string::npos)
      << refused->body;
  EXPECT_TRUE(extra.WaitForClose(5));

  // The connections admitted keep working.
  StatusOr<ClientResponse> still = open.front().Get("/healthz");
  ASSERT_TRUE(still.ok()) << still.status().ToString();
  EXPECT_EQ(still->status, 200);
  EXPECT_EQ(open.front().connections_opened(), 1);

  // A closed connection frees its slot once the server has seen the close.
  open.pop_back();
  EXPECT_TRUE(WaitUntil(
      [&] {
        HttpClient next = daemon_->Client();
        StatusOr<ClientResponse> health = next.Get("/healthz");
        return health.ok() && health->status == 200;
      },
      ScaledTimeout(5), 0.05));
}

TEST(FurrowdFileLimitTest, RaisesItsSoftFileLimitToServeMaxConnections) {
  constexpr int kConnections = 1100;
  rlimit original{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &original), 0);
  server::HttpServerOptions options;
  options.max_connections = kConnections + 100;
  const rlim_t needed = static_cast<rlim_t>(server::FileDescriptorsNeeded(options));
  if (original.rlim_max < needed + kConnections + 64) {
    GTEST_SKIP() << "the hard RLIMIT_NOFILE " << original.rlim_max << " is too low";
  }
  // furrowd inherits a soft limit of 1024, too low for its connections.
  rlimit low = original;
  low.rlim_cur = 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  FurrowdOptions furrowd_options;
  furrowd_options.args = {"--max-connections",
                          std::to_string(options.max_connections),
                          "--max-connections-per-address",
                          std::to_string(options.max_connections),
                          "--header-timeout-s",
                          "60",
                          "--domain",
                          std::to_string(TestDdsDomain())};
  auto started = FurrowdProcess::Start(furrowd_options);
  rlimit raised = original;
  raised.rlim_cur = std::max<rlim_t>(original.rlim_cur, needed + kConnections + 64);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &raised), 0);
  ASSERT_TRUE(started.ok()) << started.status().ToString();
  std::unique_ptr<FurrowdProcess> furrowd = std::move(started).value();

  std::ifstream limits("/proc/" + std::to_string(furrowd->pid()) + "/limits");
  std::string line;
  while (std::getline(limits, line) && line.rfind("Max open files", 0) != 0) {
  }
  ASSERT_FALSE(line.empty());
  EXPECT_GE(std::stoul(line.substr(26)), needed) << line;

  std::vector<HttpClient> idle;
  for (int i = 0; i < kConnections; ++i) {
    idle.emplace_back(furrowd->port(), 10);
    ASSERT_TRUE(idle.back().Connect().ok()) << i;
  }
  HttpClient client = furrowd->Client();
  StatusOr<ClientResponse> health = client.Get("/healthz");
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(health->status, 200);
  ::setrlimit(RLIMIT_NOFILE, &original);
}

TEST(FurrowdFileLimitTest, MaxConnectionsBeyondTheHardFileLimitIsAFatalListenError) {
  rlimit limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &limit), 0);
  server::HttpServerOptions options;
  options.max_connections = 1000000;
  if (limit.rlim_max >= static_cast<rlim_t>(server::FileDescriptorsNeeded(options))) {
    GTEST_SKIP() << "the hard RLIMIT_NOFILE " << limit.rlim_max << " covers a million";
  }
  FurrowdOptions furrowd_options;
  furrowd_options.args = {"--max-connections", "1000000", "--domain",
                          std::to_string(TestDdsDomain())};
  auto started = FurrowdProcess::Start(furrowd_options);
  ASSERT_FALSE(started.ok());
  EXPECT_NE(started.status().message().find("file descriptors"), std::string::npos)
      << started.status().ToString();
  EXPECT_NE(started.status().message().find("\"step\":\"listen\""), std::string::npos)
      << started.status().ToString();
}

TEST(FurrowdFileLimitTest, MaxConnectionsOutOfRangeExitsWithCode2) {
  for (const char* bad : {"0", "-1", "1000001", "many"}) {
    CommandResult result = RunFurrowd({"--max-connections", bad});
    EXPECT_EQ(result.exit_code, 2) << bad << ": " << result.stderr_text;
  }
}

}  // namespace
}  // namespace furrow::testing
