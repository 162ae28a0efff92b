// Crash safety: furrowd is killed with SIGKILL at random moments, 20 times, while a robot (a
// real RobotLink in this process, one for the whole test: it reconnects to each new furrowd)
// streams telemetry and a client posts fields. After each kill, with furrowd down, the database
// file passes PRAGMA integrity_check and holds every telemetry sample the robot had an ack for;
// after each restart every field whose POST was answered 201 reads back byte for byte. At the
// end every sample sent is stored exactly once. FURROW_CRASH_SEED=<n> replays a run's kill times.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include "fleet_support.h"
#include "support/fault_support.h"
#include "support/furrowd_process.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

constexpr int kKills = 20;
// The poster's requests are cut short so that it notices a kill at once. The test's own requests
// get kProgressTimeoutS: the checks after a restart read every field and a report over every
// sample so far, which took longer than the short timeout under TSan.
constexpr double kHttpTimeoutS = 2;
// Discovery, the re-send of kept samples and the first ack after a restart take well under a
// second here; the margin covers a loaded CI machine.
constexpr double kProgressTimeoutS = 15;
constexpr int kMaxKillDelayMs = 600;
constexpr int kSamplesPerBatch = 10;
constexpr auto kTelemetryPeriod = std::chrono::milliseconds(10);  // 1000 samples/s
constexpr auto kPostPeriod = std::chrono::milliseconds(10);

std::string Tail(const std::string& text, size_t bytes = 1500) {
  return text.size() <= bytes ? text : "..." + text.substr(text.size() - bytes);
}

struct CreatedField {
  int64_t id = 0;
  std::string body;  // the 201 response's
  std::string etag;
};

// Posts a new field every kPostPeriod to the furrowd of the moment (port 0: none is up) and
// keeps every one answered 201. A POST whose connection died with furrowd has an unknown
// outcome and is not kept; any HTTP answer other than 201 is.
class FieldPoster {
 public:
  explicit FieldPoster(std::string token) : token_(std::move(token)) {
    thread_ = std::thread([this] { Run(); });
  }
  ~FieldPoster() { Stop(); }

  void SetPort(uint16_t port) { port_ = port; }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::vector<CreatedField> Created() const {
    std::lock_guard<std::mutex> lock(mu_);
    return created_;
  }
  size_t created_count() const {
    std::lock_guard<std::mutex> lock(mu_);
    return created_.size();
  }
  std::vector<std::string> Unexpected() const {
    std::lock_guard<std::mutex> lock(mu_);
    return unexpected_;
  }

 private:
  void Run() {
    std::unique_ptr<HttpClient> client;
    for (int64_t n = 0; !stop_; ++n) {
      std::this_thread::sleep_for(kPostPeriod);
      const uint16_t port = port_;
      if (port == 0) continue;
      if (!client || client->port() != port)
        client = std::make_unique<HttpClient>(port, kHttpTimeoutS);
      const std::string body =
          R"({"name":"crash-)" + std::to_string(n) + R"(","boundary":[[0,0],[10,0],[10,5],[0,5]]})";
      StatusOr<ClientResponse> response =
          client->Post("/v1/fields", body, {{"Content-Type", "application/json"}, Bearer(token_)});
      if (!response.ok()) {
        client.reset();  // furrowd died under it (or is not up yet)
        continue;
      }
      std::lock_guard<std::mutex> lock(mu_);
      if (response->status != 201) {
        unexpected_.push_back(std::to_string(response->status) + " " + response->body);
        continue;
      }
      json parsed = json::parse(response->body, nullptr, false);
      created_.push_back(
          {parsed.value("id", int64_t{0}), response->body, response->Header("ETag")});
    }
  }

  const std::string token_;
  std::atomic<uint16_t> port_{0};
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::vector<CreatedField> created_;
  std::vector<std::string> unexpected_;
  std::thread thread_;
};

// Sends kSamplesPerBatch samples of one run every kTelemetryPeriod, seqs ascending from 0.
class TelemetryStream {
 public:
  TelemetryStream(fleet::RobotLink& link, int64_t mission_id, int64_t run_id)
      : link_(link), mission_id_(mission_id), run_id_(run_id) {
    thread_ = std::thread([this] { Run(); });
  }
  ~TelemetryStream() { Stop(); }

  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // The highest seq furrowd acknowledged: the link keeps exactly the samples not yet covered by
  // an ack, and with one mission sent in seq order those are the last ones sent.
  int64_t AckedSeq() const {
    std::lock_guard<std::mutex> lock(mu_);
    return next_seq_ - 1 - static_cast<int64_t>(link_.unacked_samples());
  }
  int64_t sent() const {
    std::lock_guard<std::mutex> lock(mu_);
    return next_seq_;
  }
  std::string failure() const {
    std::lock_guard<std::mutex> lock(mu_);
    return failure_;
  }

 private:
  void Run() {
    while (!stop_) {
      std::this_thread::sleep_for(kTelemetryPeriod);
      std::lock_guard<std::mutex> lock(mu_);
      std::vector<fleet::TelemetrySample> samples(kSamplesPerBatch);
      for (fleet::TelemetrySample& s : samples) {
        s.seq = next_seq_++;
        s.t_s = 0.02 * static_cast<double>(s.seq);
        s.x_m = 0.01 * static_cast<double>(s.seq);
        s.speed_mps = 0.5;
      }
      // Written with no furrowd up too: the link keeps the samples and re-sends them.
      Status sent = link_.SendTelemetry(mission_id_, run_id_, std::move(samples));
      if (!sent.ok() && failure_.empty()) failure_ = sent.ToString();
    }
  }

  fleet::RobotLink& link_;
  const int64_t mission_id_;
  const int64_t run_id_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;  // held across a send, so that next_seq_ matches what the link keeps
  int64_t next_seq_ = 0;
  std::string failure_;
  std::thread thread_;
};

uint32_t CrashSeed() {
  if (const char* given = std::getenv("FURROW_CRASH_SEED")) {
    return static_cast<uint32_t>(std::strtoul(given, nullptr, 10));
  }
  return std::random_device{}();
}

StatusOr<json> GetJson(HttpClient& client, const std::string& target, const std::string& token) {
  StatusOr<ClientResponse> response = client.Get(target, {Bearer(token)});
  if (!response.ok()) return response.status();
  if (response->status != 200) {
    return Status::Internal("GET " + target + ": " + std::to_string(response->status) + " " +
                            response->body);
  }
  json parsed = json::parse(response->body, nullptr, false);
  if (parsed.is_discarded()) return Status::Internal("GET " + target + ": not JSON");
  return parsed;
}

// Every field in `created` reads back as its 201 body: by GET for those from index `from` on
// (created since the previous restart), and in the paged list for all (the list item of a
// native field is the same resource). Returns what is missing or different, "" when all match.
std::string CheckFields(HttpClient& client, const std::string& token,
                        const std::vector<CreatedField>& created, size_t from) {
  for (size_t i = from; i < created.size(); ++i) {
    const CreatedField& field = created[i];
    const std::string target = "/v1/fields/" + std::to_string(field.id);
    StatusOr<ClientResponse> response = client.Get(target, {Bearer(token)});
    if (!response.ok()) return "GET " + target + " failed: " + response.status().ToString();
    if (response->status != 200 || response->body != field.body ||
        response->Header("ETag") != field.etag) {
      return "field " + std::to_string(field.id) + " (POST answered 201 with " + field.body +
             ", ETag " + field.etag + ") reads back as " + std::to_string(response->status) + " " +
             response->body + ", ETag " + response->Header("ETag");
    }
  }
  std::map<int64_t, std::string> listed;
  std::string page_token;
  do {
    std::string target = "/v1/fields?page_size=500";
    if (!page_token.empty()) target += "&page_token=" + page_token;
    StatusOr<json> page = GetJson(client, target, token);
    if (!page.ok()) return page.status().ToString();
    for (const json& item : (*page)["fields"]) listed[item.value("id", int64_t{0})] = item.dump();
    page_token =
        (*page)["next_page_token"].is_string() ? (*page)["next_page_token"].get<std::string>() : "";
  } while (!page_token.empty());
  for (const CreatedField& field : created) {
    auto it = listed.find(field.id);
    if (it == listed.end()) {
      return "field " + std::to_string(field.id) + " (POST answered 201) is not listed";
    }
    if (it->second != field.body) {
      return "field " + std::to_string(field.id) + " is listed as " + it->second +
             ", its POST answered " + field.body;
    }
  }
  return "";
}

// With furrowd down: the file is sound and holds every seq in [0, acked_seq] of the run.
std::string CheckDatabaseOffline(const std::string& path, int64_t run_id, int64_t acked_seq) {
  OfflineDatabase db(path);
  const std::string integrity = db.IntegrityCheck();
  if (integrity != "ok") return "PRAGMA integrity_check: " + integrity;
  const std::string run = std::to_string(run_id);
  const int64_t stored = db.Int("SELECT count(*) FROM telemetry WHERE run_id = " + run +
                                " AND seq <= " + std::to_string(acked_seq));
  if (stored == acked_seq + 1) return "";
  // 0 when seq 0 is absent, else the successor of the first stored seq that has none.
  const int64_t first_missing = db.Int(
      "SELECT CASE WHEN NOT EXISTS (SELECT 1 FROM telemetry WHERE run_id = " + run +
      " AND seq = 0) THEN 0 ELSE (SELECT min(t.seq) + 1 FROM telemetry t WHERE t.run_id = " + run +
      " AND NOT EXISTS (SELECT 1 FROM telemetry u WHERE u.run_id = t.run_id AND u.seq = "
      "t.seq + 1)) END");
  return "the robot had acks up to seq " + std::to_string(acked_seq) + " but the file holds " +
         std::to_string(stored) + " of those " + std::to_string(acked_seq + 1) +
         " samples; the first missing seq is " + std::to_string(first_missing);
}

TEST(CrashSafetyTest, AcknowledgedWritesSurviveSigkillAtRandomMoments) {
  const uint32_t seed = CrashSeed();
  std::cout << "[ crash    ] FURROW_CRASH_SEED=" << seed << std::endl;
  RecordProperty("crash_seed", std::to_string(seed));
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> kill_delay_ms(0, kMaxKillDelayMs);
  const auto started = std::chrono::steady_clock::now();

  FurrowdOptions options;
  options.args = {"--domain", std::to_string(TestDdsDomain()), "--robot-lease-s", "1"};
  StatusOr<std::unique_ptr<FurrowdProcess>> started_daemon = FurrowdProcess::Start(options);
  ASSERT_TRUE(started_daemon.ok()) << started_daemon.status().ToString();
  FurrowdProcess& daemon = **started_daemon;
  const std::string token = daemon.admin_token();
  ASSERT_FALSE(token.empty());

  // furrowd stores a robot's telemetry only for a mission dispatched to it.
  ScriptedRobot robot("crash-r1");
  robot.Report();
  int64_t mission_id = 0;
  int64_t run_id = 0;
  {
    HttpClient client = daemon.Client(kProgressTimeoutS);
    const HeaderList headers = {{"Content-Type", "application/json"}, Bearer(token)};
    StatusOr<ClientResponse> field = client.Post(
        "/v1/fields", R"({"name":"small","boundary":[[0,0],[12,0],[12,6],[0,6]]})", headers);
    ASSERT_TRUE(field.ok() && field->status == 201) << (field.ok() ? field->body : "");
    const json mission_request = {{"field_id", json::parse(field->body)["id"]},
                                  {"order", "paper"},
                                  {"swath_width_m", 1.0},
                                  {"measure_coverage", false}};
    StatusOr<ClientResponse> mission = client.Post("/v1/missions", mission_request.dump(), headers);
    ASSERT_TRUE(mission.ok() && mission->status == 201) << (mission.ok() ? mission->body : "");
    mission_id = json::parse(mission->body)["id"].get<int64_t>();
    ASSERT_TRUE(WaitUntil(
        [&] {
          StatusOr<json> robot_view = GetJson(client, "/v1/robots/" + robot.id(), token);
          return robot_view.ok() && robot_view->value("status", "") == "online";
        },
        kProgressTimeoutS));
    StatusOr<ClientResponse> dispatched =
        client.Post("/v1/missions/" + std::to_string(mission_id) + "/dispatch",
                    R"({"robot_id":")" + robot.id() + "\"}", headers);
    ASSERT_TRUE(dispatched.ok() && dispatched->status == 202)
        << (dispatched.ok() ? dispatched->body : dispatched.status().ToString());
    std::optional<fleet::MissionOrder> order = robot.WaitForOrder(1, kProgressTimeoutS);
    ASSERT_TRUE(order);
    robot.Work(*order, fleet::RobotMode::kRunning);
    run_id = order->run_id;
  }
  const std::string report = "/v1/missions/" + std::to_string(mission_id) + "/report";

  TelemetryStream telemetry(robot.link(), mission_id, run_id);
  FieldPoster poster(token);
  poster.SetPort(daemon.port());

  size_t fields_checked = 0;
  for (int kill = 1; kill <= kKills; ++kill) {
    SCOPED_TRACE("kill " + std::to_string(kill) + " of " + std::to_string(kKills) +
                 ", FURROW_CRASH_SEED=" + std::to_string(seed));
    // Both writers made progress on this furrowd, so that the kill lands while they flow.
    const int64_t acked_before = telemetry.AckedSeq();
    const size_t created_before = poster.created_count();
    ASSERT_TRUE(WaitUntil(
        [&] {
          return telemetry.AckedSeq() > acked_before && poster.created_count() > created_before;
        },
        kProgressTimeoutS))
        << "no progress on furrowd within " << kProgressTimeoutS << " s: acked seq "
        << telemetry.AckedSeq() << " (was " << acked_before << "), " << telemetry.sent()
        << " samples sent, " << poster.created_count() << " fields created (was " << created_before
        << "); furrowd stderr: " << Tail(daemon.StderrText());
    std::this_thread::sleep_for(std::chrono::milliseconds(kill_delay_ms(random)));

    poster.SetPort(0);
    daemon.Kill();
    const int64_t acked_seq = telemetry.AckedSeq();
    const std::string offline = CheckDatabaseOffline(daemon.database_path(), run_id, acked_seq);
    ASSERT_EQ(offline, "") << "after the kill, before the restart";

    ASSERT_TRUE(daemon.Restart().ok()) << Tail(daemon.StderrText());
    poster.SetPort(daemon.port());
    const std::vector<CreatedField> created = poster.Created();
    HttpClient client = daemon.Client(kProgressTimeoutS);
    ASSERT_EQ(CheckFields(client, token, created, fields_checked), "") << "after the restart";
    fields_checked = created.size();
    StatusOr<json> summary = GetJson(client, report, token);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    EXPECT_GE((*summary)["seq"]["contiguous"].get<int64_t>(), acked_seq) << summary->dump();
  }

  poster.Stop();
  telemetry.Stop();
  EXPECT_EQ(telemetry.failure(), "");
  EXPECT_EQ(poster.Unexpected(), std::vector<std::string>());
  const int64_t sent = telemetry.sent();
  // What was never acknowledged is re-sent by the robot until it is.
  EXPECT_TRUE(WaitUntil([&] { return robot.link().unacked_samples() == 0; }, kProgressTimeoutS))
      << robot.link().unacked_samples() << " of " << sent << " samples still unacknowledged";
  EXPECT_EQ(robot.link().dropped_samples(), 0);
  HttpClient client = daemon.Client(kProgressTimeoutS);
  StatusOr<json> summary = GetJson(client, report, token);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ((*summary)["sample_count"], sent) << summary->dump();
  EXPECT_EQ((*summary)["seq"]["contiguous"], sent - 1) << summary->dump();
  EXPECT_EQ((*summary)["seq"]["missing"], 0) << summary->dump();

  StatusOr<int> exit_code = daemon.Stop(kProgressTimeoutS);
  ASSERT_TRUE(exit_code.ok()) << exit_code.status().ToString();
  EXPECT_EQ(*exit_code, 0);
  EXPECT_EQ(OfflineDatabase(daemon.database_path()).IntegrityCheck(), "ok");
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << "[ crash    ] " << kKills << " kills, " << sent << " samples, "
            << poster.created_count() << " fields acknowledged and checked, " << took_s << " s"
            << std::endl;
}

}  // namespace
}  // namespace furrow::testing
