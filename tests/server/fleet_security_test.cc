// DDS Security end to end with real processes on loopback: certificates from the real
// deploy/dds-security/make-certs.sh, a secured furrowd and a secured furrow-agent (sim backend)
// on a DDS domain of this test process's own. The secured pair runs a mission to completion
// while participants without certificates on the same domain (one claiming to be the same
// robot) see no mission and get nothing into the database; robot r1's certificate cannot act
// as robot r2; a bad security folder stops furrowd and the agent at startup with a message. A
// robot enrolled with `furrowd robot enroll` completes a mission; after `furrowd robot revoke`
// and SIGHUP it is refused and goes offline while r1 works on; enroll and revoke errors exit 2.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "dds/fleet_link.h"
#include "dds/security_certs.h"
#include "server/api_fixture.h"
#include "server/fleet_support.h"
#include "support/child_process.h"
#include "support/dds_domain.h"

#ifndef FURROW_AGENT
#error "FURROW_AGENT must name the furrow-agent binary"
#endif

namespace furrow::testing {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int64_t kInjectedSeq = 1000000;  // far above any real sample's seq
constexpr double kInjectedX_m = 999.0;

class FleetSecurityTest : public ApiTest {
 protected:
  void SetUp() override {
    ASSERT_TRUE(certs_.ok()) << certs_.log();
    ApiTest::SetUp();
  }

  FurrowdOptions Options() const override {
    FurrowdOptions options;
    options.args = {
        "--domain", std::to_string(domain_), "--dispatch-resend-s", "0.5", "--log-level",
        "warn",     "--dds-security",        certs_.dir()};
    return options;
  }

  std::unique_ptr<ChildProcess> StartAgent(const std::string& robot_id) {
    StatusOr<std::unique_ptr<ChildProcess>> agent = ChildProcess::Start(
        FURROW_AGENT,
        {"--robot-id", robot_id, "--backend", "sim", "--time-scale", "40", "--domain",
         std::to_string(domain_), "--liveliness-lease-s", "1", "--dds-security", certs_.dir()});
    EXPECT_TRUE(agent.ok()) << agent.status().ToString();
    return agent.ok() ? std::move(agent).value() : nullptr;
  }

  template <typename Probe>
  bool WaitFor(Probe probe, double timeout_s) {
    return WaitUntil(probe, timeout_s, 0.05);
  }

  json Robots() { return Json(Call("GET", "/v1/robots", viewer_))["robots"]; }

  int64_t DispatchedMission(const std::string& robot_id) {
    const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
    ClientResponse dispatched =
        Call("POST", "/v1/missions/" + std::to_string(mission) + "/dispatch", operator_,
             json{{"robot_id", robot_id}}.dump());
    EXPECT_EQ(dispatched.status, 202) << dispatched.body;
    return mission;
  }

  json CertificateOf(const std::string& robot_id) {
    for (const json& robot : Robots()) {
      if (robot["id"] == robot_id) return robot.value("certificate", json());
    }
    return json();
  }

  bool RobotIs(const std::string& id, const std::string& status) {
    ClientResponse response = Call("GET", "/v1/robots/" + id, viewer_);
    return response.status == 200 && Json(response).value("status", "") == status;
  }

  std::string MissionStatus(int64_t mission) {
    return Json(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_))
        .value("status", "");
  }

  json Telemetry(int64_t mission, int64_t after_seq) {
    return Json(Call("GET",
                     "/v1/missions/" + std::to_string(mission) +
                         "/telemetry?limit=100000&after_seq=" + std::to_string(after_seq),
                     viewer_))["samples"];
  }

  const int domain_ = TestDdsDomain();
  const TestCerts certs_{{"r1", "r2"}};
};

TEST_F(FleetSecurityTest, SecuredAgentCompletesAMissionAndOutsidersGetNothing) {
  // Outsiders without certificates, on the same domain and loopback profile: one claims to be
  // r1, the robot the mission goes to, the other a robot furrowd has never seen.
  ScriptedRobot intruder("r1");
  ScriptedRobot stranger("r3");
  intruder.Report();
  stranger.Report();

  const Clock::time_point started = Clock::now();
  auto agent = StartAgent("r1");
  ASSERT_NE(agent, nullptr);
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online"); }, 30))
      << "agent: " << agent->StderrText() << "\nfurrowd: " << daemon_->StderrText();
  // A figure for the notes, not a limit (the unsecured fleet tests need no such line).
  std::printf("[ measure  ] secured agent started -> robot online over HTTP in %.0f ms\n",
              std::chrono::duration<double, std::milli>(Clock::now() - started).count());

  const int64_t mission = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  ClientResponse dispatched = Call("POST", "/v1/missions/" + std::to_string(mission) + "/dispatch",
                                   operator_, json{{"robot_id", "r1"}}.dump());
  ASSERT_EQ(dispatched.status, 202) << dispatched.body;
  const int64_t run =
      Json(Call("GET", "/v1/missions/" + std::to_string(mission), viewer_))["current_run_id"];
  // While the secured robot works, the intruder streams telemetry for the same run.
  int64_t seq = kInjectedSeq;
  ASSERT_TRUE(WaitFor(
      [&] {
        fleet::TelemetrySample sample;
        sample.seq = seq++;
        sample.x_m = kInjectedX_m;
        EXPECT_TRUE(intruder.link().SendTelemetry(mission, run, {sample}).ok());
        return MissionStatus(mission) == "completed";
      },
      90))
      << MissionStatus(mission) << "\nagent: " << agent->StderrText();

  // The robot's last batch may be stored a moment after its completion state.
  ASSERT_TRUE(WaitFor(
      [&] {
        const json report =
            Json(Call("GET", "/v1/missions/" + std::to_string(mission) + "/report", viewer_));
        return report["seq"]["missing"] == 0 && report["metrics"]["outcome"] == "reached_end";
      },
      10));
  const json samples = Telemetry(mission, -1);
  ASSERT_GT(samples.size(), 100u);
  EXPECT_EQ(samples.back()["seq"].get<int64_t>(), static_cast<int64_t>(samples.size()) - 1);
  for (const json& sample : samples) ASSERT_NE(sample["x_m"].get<double>(), kInjectedX_m);
  EXPECT_TRUE(Telemetry(mission, kInjectedSeq - 1).empty());
  EXPECT_GT(seq, kInjectedSeq + 10) << "the intruder sent while the mission ran";

  // Outsiders heard no mission, and furrowd never heard of r3.
  EXPECT_EQ(intruder.order_count(), 0u);
  EXPECT_EQ(stranger.order_count(), 0u);
  EXPECT_FALSE(intruder.link().link_up());
  const json robots = Robots();
  ASSERT_EQ(robots.size(), 1u) << robots.dump();
  EXPECT_EQ(robots[0]["id"], "r1") << robots.dump();
}

TEST_F(FleetSecurityTest, RobotCertificateCannotActAsAnotherRobot) {
  // r1's identity in robot r2's partition: Access Permissions refuses r2's readers and writers.
  fleet::RobotLinkOptions options;
  options.robot_id = "r2";
  options.dds = TestDds("impostor");
  options.dds.security_dir = certs_.dir();
  options.dds.security_identity = "robot.r1";
  auto impostor = fleet::RobotLink::Create(options, {});
  ASSERT_FALSE(impostor.ok());
  EXPECT_EQ(impostor.status().code(), StatusCode::kInternal) << impostor.status().ToString();
  // With its own identity r2 joins (the refusal above is the permissions' doing).
  options.dds.security_identity = "";
  auto r2 = fleet::RobotLink::Create(options, {});
  ASSERT_TRUE(r2.ok()) << r2.status().ToString();
  fleet::RobotState state;
  state.robot_id = "r2";
  ASSERT_TRUE((*r2)->PublishState(state).ok());
  EXPECT_TRUE(WaitFor([&] { return RobotIs("r2", "online"); }, 30)) << daemon_->StderrText();
}

TEST_F(FleetSecurityTest, EnrolledRobotWorksAndRevokedOneIsRefusedAfterSighup) {
  CommandResult enroll =
      RunFurrowd({"robot", "enroll", "r3", "--days", "30", "--dds-security", certs_.dir()});
  ASSERT_EQ(enroll.exit_code, 0) << enroll.stderr_text;
  auto r1 = StartAgent("r1");
  auto r3 = StartAgent("r3");
  ASSERT_NE(r1, nullptr);
  ASSERT_NE(r3, nullptr);
  ASSERT_TRUE(WaitFor([&] { return RobotIs("r1", "online") && RobotIs("r3", "online"); }, 30))
      << "r3: " << r3->StderrText() << "\nfurrowd: " << daemon_->StderrText();
  const int64_t first = DispatchedMission("r3");
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(first) == "completed"; }, 90))
      << MissionStatus(first) << "\nr3: " << r3->StderrText();
  // The expiry from the folder: r3's 30 days, r1's make-certs.sh default of 365.
  const std::string r3_not_after = CertificateOf("r3").value("not_after", "");
  const std::string r1_not_after = CertificateOf("r1").value("not_after", "");
  ASSERT_EQ(r3_not_after.size(), std::string("2027-01-20T12:00:00Z").size()) << Robots().dump();
  EXPECT_EQ(r3_not_after.back(), 'Z');
  EXPECT_LT(r3_not_after, r1_not_after);  // ISO 8601 UTC orders as text

  CommandResult revoke = RunFurrowd({"robot", "revoke", "r3", "--dds-security", certs_.dir()});
  ASSERT_EQ(revoke.exit_code, 0) << revoke.stderr_text;
  EXPECT_NE(revoke.stderr_text.find("SIGHUP"), std::string::npos) << revoke.stderr_text;
  EXPECT_EQ(CertificateOf("r3"), json({{"not_after", nullptr}})) << Robots().dump();
  ASSERT_EQ(::kill(daemon_->pid(), SIGHUP), 0);
  ASSERT_TRUE(daemon_->WaitForLogEvent("fleet_link_reloaded", 20)) << daemon_->StderrText();

  // r3's agent runs on with the files it loaded; furrowd no longer accepts it. r1 stays online
  // throughout and completes a mission dispatched after the reload.
  const int64_t second = DispatchedMission("r1");
  bool r1_stayed_online = true;
  ASSERT_TRUE(WaitFor(
      [&] {
        r1_stayed_online = r1_stayed_online && !RobotIs("r1", "offline");
        return RobotIs("r3", "offline");
      },
      fleet::kRejoinAfterReloadS + 10))
      << daemon_->StderrText();
  EXPECT_TRUE(r1_stayed_online);
  ASSERT_TRUE(WaitFor([&] { return MissionStatus(second) == "completed"; }, 90))
      << MissionStatus(second) << "\nr1: " << r1->StderrText();
  EXPECT_TRUE(r3->running());
  const int64_t refused = CreateMission(CreateField(kSmallField), {{"swath_width_m", 0.5}});
  ClientResponse to_r3 = Call("POST", "/v1/missions/" + std::to_string(refused) + "/dispatch",
                              operator_, json{{"robot_id", "r3"}}.dump());
  EXPECT_EQ(to_r3.status, 409) << to_r3.body;
  EXPECT_TRUE(RobotIs("r3", "offline"));
}

TEST_F(FleetSecurityTest, EnrollAndRevokeErrorsExitTwo) {
  const auto expect_usage_error = [](const std::vector<std::string>& args,
                                     const std::string& says) {
    CommandResult result = RunFurrowd(args);
    EXPECT_EQ(result.exit_code, 2) << result.stderr_text;
    EXPECT_NE(result.stderr_text.find(says), std::string::npos) << result.stderr_text;
  };
  const std::string& dir = certs_.dir();
  expect_usage_error({"robot", "enroll", "r1", "--dds-security", dir}, "already enrolled");
  expect_usage_error({"robot", "enroll", "r 1", "--dds-security", dir}, "may hold only");
  expect_usage_error({"robot", "enroll", "r4"}, "--dds-security");
  expect_usage_error({"robot", "revoke", "r9", "--dds-security", dir}, "nothing to revoke");
  expect_usage_error({"robot", "enroll", "r4", "--days", "0", "--dds-security", dir}, "--days");
  // A robot's copy of the folder holds no CA keys.
  const std::string robot_copy = std::filesystem::path(dir).parent_path().string() + "/copy";
  std::filesystem::copy(dir, robot_copy, std::filesystem::copy_options::recursive);
  std::filesystem::remove_all(robot_copy + "/ca");
  expect_usage_error({"robot", "enroll", "r4", "--dds-security", robot_copy},
                     "ca/identity_ca.key.pem");
  EXPECT_FALSE(std::filesystem::exists(dir + "/robot.r4.cert.pem"));
}

// A folder without the files: furrowd (exit 1, a fatal log line naming the file) and the agent
// (exit 2, a message naming it) stop at startup; a path that is no folder is a usage error.
TEST(FleetSecurityStartup, BadSecurityFolderStopsFurrowdAndAgent) {
  const std::string base = ::testing::TempDir() + "furrow-badsec-" + std::to_string(getpid());
  const std::string empty_dir = base + "/empty";
  std::filesystem::create_directories(empty_dir);
  const std::string domain = std::to_string(TestDdsDomain());

  CommandResult furrowd = RunFurrowd({"--listen", "127.0.0.1:0", "--data-dir", base + "/data",
                                      "--domain", domain, "--dds-security", empty_dir});
  EXPECT_EQ(furrowd.exit_code, 1) << furrowd.stderr_text;
  bool named = false;
  for (const json& line : JsonLogLines(furrowd.stderr_text, "fatal")) {
    named = named ||
            line.value("error", "").find(empty_dir + "/identity_ca.cert.pem") != std::string::npos;
  }
  EXPECT_TRUE(named) << furrowd.stderr_text;
  CommandResult usage = RunFurrowd({"--dds-security", base + "/nonexistent"});
  EXPECT_EQ(usage.exit_code, 2) << usage.stderr_text;

  CommandResult agent = RunCommand(
      FURROW_AGENT, {"--robot-id", "r1", "--domain", domain, "--dds-security", empty_dir});
  EXPECT_EQ(agent.exit_code, 2) << agent.stderr_text;
  EXPECT_NE(agent.stderr_text.find("identity_ca.cert.pem"), std::string::npos) << agent.stderr_text;
  CommandResult agent_usage =
      RunCommand(FURROW_AGENT, {"--robot-id", "r1", "--dds-security", base + "/nonexistent"});
  EXPECT_EQ(agent_usage.exit_code, 2) << agent_usage.stderr_text;
  std::error_code ec;
  std::filesystem::remove_all(base, ec);
}

}  // namespace
}  // namespace furrow::testing
