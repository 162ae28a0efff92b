// The agent's progress file in-process: written atomically while a mission runs, read by an
// agent constructed after a crash (the first one is dropped without Shutdown(), as SIGKILL
// leaves it), which resumes the run where it stopped; and every kind of unusable file makes
// the agent start clean with one log line saying why.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "agent_harness.h"
#include "progress_file.h"

namespace furrow::agent {
namespace {

// The small mission for a robot that turns on the spot: its stops let the unicycle plant stay
// within the 10 cm the resume checks demand; a car's version ends on a 0.15 m join arc that
// the sim's controller tracks 13.6 cm wide (a tracking figure, not a resume one).
Mission ResumeMission() {
  PlanParams params;
  params.order = CellOrderMethod::kPaper;
  params.measure_coverage = false;
  params.swath_width_m = 0.5;
  params.robot.kinematics = Kinematics::kDifferential;
  StatusOr<Mission> mission =
      Plan(Field{"small", ::furrow::testing::Rect(0, 0, 3, 1.5), {}}, params);
  EXPECT_TRUE(mission.ok()) << mission.status().message();
  return *mission;
}

using fleet::RobotMode;
using namespace testing_support;

class AgentResumeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("furrow-agent-resume-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "progress-r1.json").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  AgentConfig ConfigWithFile() {
    AgentConfig config = Config();
    config.progress_path = path_;
    config.log = [this](const std::string& event, const std::string& message) {
      logs_.push_back(event + ": " + message);
    };
    return config;
  }
  std::vector<std::string> LogsOf(const std::string& event) const {
    std::vector<std::string> out;
    for (const std::string& line : logs_) {
      if (line.rfind(event + ": ", 0) == 0) out.push_back(line);
    }
    return out;
  }
  void WriteFile(const std::string& text) const { std::ofstream(path_) << text; }

  // Drives mission 7 for `ticks` control periods (pausing after `pause_after` when >= 0) and
  // drops the agent without Shutdown(), as a SIGKILL would.
  std::vector<fleet::TelemetrySample> RunAndCrash(int ticks, int pause_after = -1) {
    Harness h(ConfigWithFile());
    h.agent.OnMission(OrderFor(ResumeMission(), 7, 3));
    for (int i = 0; i < ticks; ++i) {
      if (i == pause_after) h.agent.OnCommand(CommandFor(fleet::CommandKind::kPause, 7, 11));
      h.Tick();
    }
    EXPECT_TRUE(h.agent.active());
    return h.link.AllSamples();
  }

  std::filesystem::path dir_;
  std::string path_;
  std::vector<std::string> logs_;
};

TEST_F(AgentResumeTest, ProgressIsWrittenWhileRunningAndRemovedAtTheEnd) {
  Harness h(ConfigWithFile());
  h.agent.OnMission(OrderFor(ResumeMission(), 7, 3));
  h.Tick();
  StatusOr<AgentProgress> first = ReadProgressFile(path_);
  ASSERT_TRUE(first.ok()) << first.status().message();  // written on acceptance
  EXPECT_EQ(first->mission_id, 7);
  EXPECT_EQ(first->dispatch_id, 3u);
  EXPECT_EQ(first->path_hash, OrderPathHash(OrderFor(ResumeMission(), 7, 3)));
  h.Tick(5 * 50);  // 5 s at 50 Hz: written once a second
  StatusOr<AgentProgress> later = ReadProgressFile(path_);
  ASSERT_TRUE(later.ok());
  EXPECT_GT(later->path_s_m, first->path_s_m);
  EXPECT_GT(later->last_seq, 30);
  EXPECT_GE(h.agent.state().last_seq, later->last_seq);
  EXPECT_LE(h.agent.state().last_seq - later->last_seq, 10);  // at most 1 s old at 10 Hz
  EXPECT_FALSE(std::filesystem::exists(path_ + ".tmp"));
  ASSERT_TRUE(h.RunToEnd());
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
  EXPECT_FALSE(std::filesystem::exists(path_));
}

TEST_F(AgentResumeTest, ARestartedAgentResumesTheRunWhereItStopped) {
  const std::vector<fleet::TelemetrySample> before = RunAndCrash(20 * 50);
  StatusOr<AgentProgress> saved = ReadProgressFile(path_);
  ASSERT_TRUE(saved.ok());

  Harness h(ConfigWithFile());
  h.Tick();
  // Before its order comes back, the robot stands still and reports the mission paused.
  ASSERT_FALSE(h.link.states.empty());
  EXPECT_EQ(h.link.states.back().mission_id, 7);
  EXPECT_EQ(h.link.states.back().mode, RobotMode::kPaused);
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
  h.agent.OnMission(OrderFor(ResumeMission(), 7, 3));  // the transient-local order again
  ASSERT_TRUE(h.RunToEnd());
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
  ASSERT_EQ(LogsOf("resumed").size(), 1u);

  const std::vector<fleet::TelemetrySample> after = h.link.AllSamples();
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(after.front().seq, saved->last_seq + 1);  // numbering goes on
  for (size_t i = 1; i < after.size(); ++i) ASSERT_EQ(after[i].seq, after[i - 1].seq + 1);
  EXPECT_NEAR(after.front().t_s, saved->mission_time_s, 0.2);
  // It starts where it was saved: behind the last sample before the crash, no gap.
  EXPECT_NEAR(after.front().path_s_m, saved->path_s_m, 0.05);
  EXPECT_LE(after.front().path_s_m, before.back().path_s_m + 0.05);
  for (const fleet::TelemetrySample& s : after) ASSERT_LT(std::abs(s.lateral_error_m), 0.1);
}

// Each restart that goes on with the run counts once, in the state (for furrowd's
// resumed_after_restart event, with where it went on from) and in the file (for the next one).
TEST_F(AgentResumeTest, EachResumeCountsARestartAndSaysWhereItWentOn) {
  RunAndCrash(10 * 50);
  double resumed_at_s_m = 0;
  for (uint32_t restart = 1; restart <= 2; ++restart) {
    StatusOr<AgentProgress> saved = ReadProgressFile(path_);
    ASSERT_TRUE(saved.ok());
    EXPECT_EQ(saved->restart_count, restart - 1);
    Harness h(ConfigWithFile());
    h.Tick();
    EXPECT_EQ(h.agent.state().restart_count, restart - 1);  // not yet: waiting for the order
    h.agent.OnMission(OrderFor(ResumeMission(), 7, 3));
    h.Tick(5 * 50);
    EXPECT_EQ(h.agent.state().restart_count, restart);
    EXPECT_EQ(h.agent.state().resumed_at_s_m, saved->path_s_m);
    EXPECT_GT(saved->path_s_m, resumed_at_s_m);
    resumed_at_s_m = saved->path_s_m;
    StatusOr<AgentProgress> written = ReadProgressFile(path_);
    ASSERT_TRUE(written.ok());
    EXPECT_EQ(written->restart_count, restart);
  }  // each harness is dropped without Shutdown(), as SIGKILL leaves it
  // A fresh order starts the count again.
  std::filesystem::remove(path_);
  Harness h(ConfigWithFile());
  h.agent.OnMission(OrderFor(SmallMission(), 8, 4));
  h.Tick(50);
  EXPECT_EQ(h.agent.state().restart_count, 0u);
  EXPECT_EQ(h.agent.state().resumed_at_s_m, 0);
}

TEST_F(AgentResumeTest, APausedRunResumesPaused) {
  RunAndCrash(10 * 50, 5 * 50);
  Harness h(ConfigWithFile());
  h.agent.OnMission(OrderFor(ResumeMission(), 7, 3));
  h.Tick(100);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kPaused);
  EXPECT_EQ(h.agent.last_command().speed_mps, 0);
  EXPECT_TRUE(h.link.AllSamples().empty());  // mission time stands still
  h.agent.OnCommand(CommandFor(fleet::CommandKind::kResume, 7, 12));
  ASSERT_TRUE(h.RunToEnd());
  EXPECT_EQ(h.agent.state().mode, RobotMode::kCompleted);
}

// Each unusable file: one "progress" line with the reason, the file gone, and the agent takes
// the order from the path's start.
TEST_F(AgentResumeTest, UnusableFilesMakeTheAgentStartClean) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{\"format\":\"furrow-agent-progress\",\"version\":1,\"robot_id\":\"r1\",\"missi",
       "truncated or not JSON"},
      {"\x01\x02 not json at all", "truncated or not JSON"},
      {"{\"format\":\"furrow-agent-progress\",\"version\":2}", "format version 2"},
      {"{\"format\":\"furrow-agent-progress\",\"version\":1,\"robot_id\":\"r1\"}",
       "mission_id missing"},
  };
  for (const auto& [text, why] : cases) {
    logs_.clear();
    WriteFile(text);
    Harness h(ConfigWithFile());
    h.Tick();
    EXPECT_EQ(h.agent.state().mode, RobotMode::kIdle) << why;
    EXPECT_FALSE(std::filesystem::exists(path_)) << why;
    const std::vector<std::string> lines = LogsOf("progress");
    ASSERT_EQ(lines.size(), 1u) << why;
    EXPECT_NE(lines[0].find(why), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find("starting clean"), std::string::npos) << lines[0];
    h.agent.OnMission(OrderFor(ResumeMission(), 7, 3));
    h.Tick(50);
    ASSERT_FALSE(h.link.AllSamples().empty());
    EXPECT_EQ(h.link.AllSamples().front().seq, 0) << why;
    EXPECT_LT(h.link.AllSamples().front().path_s_m, 0.05) << why;
  }
}

TEST_F(AgentResumeTest, AFileOfAnotherRobotIsNotTakenUp) {
  RunAndCrash(5 * 50);
  AgentConfig config = ConfigWithFile();
  config.robot_id = "r2";
  Harness h(config);
  h.Tick();
  EXPECT_EQ(h.agent.state().mode, RobotMode::kIdle);
  ASSERT_EQ(LogsOf("progress").size(), 1u);
  EXPECT_NE(LogsOf("progress")[0].find("written by robot 'r1'"), std::string::npos);
}

TEST_F(AgentResumeTest, AnOrderOfAnotherMissionOrPathStartsClean) {
  RunAndCrash(5 * 50);
  {
    Harness h(ConfigWithFile());
    h.agent.OnMission(OrderFor(ResumeMission(), 8, 4));  // furrowd assigns another mission
    h.Tick(50);
    ASSERT_EQ(LogsOf("progress").size(), 2u);
    EXPECT_NE(LogsOf("progress")[1].find("furrowd assigns mission 8, not 7"), std::string::npos);
    EXPECT_EQ(h.agent.state().mission_id, 8);
    EXPECT_EQ(h.agent.state().mode, RobotMode::kRunning);
    ASSERT_FALSE(h.link.AllSamples().empty());
    EXPECT_EQ(h.link.AllSamples().front().seq, 0);
  }
  logs_.clear();
  std::filesystem::remove(path_);
  RunAndCrash(5 * 50);
  Harness h(ConfigWithFile());
  fleet::MissionOrder other_path = OrderFor(ResumeMission(), 7, 3);
  other_path.sample_step_m /= 2;
  h.agent.OnMission(other_path);
  h.Tick(50);
  ASSERT_EQ(LogsOf("progress").size(), 2u);
  EXPECT_NE(LogsOf("progress")[1].find("has another path"), std::string::npos);
  ASSERT_FALSE(h.link.AllSamples().empty());
  EXPECT_EQ(h.link.AllSamples().front().seq, 0);
}

TEST_F(AgentResumeTest, NoOrderInTimeStartsClean) {
  RunAndCrash(5 * 50);
  AgentConfig config = ConfigWithFile();
  config.resume_wait_s = 2;
  Harness h(config);
  h.Tick(50);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kPaused);  // still waiting
  h.Tick(2 * 50);
  EXPECT_EQ(h.agent.state().mode, RobotMode::kIdle);
  ASSERT_EQ(LogsOf("progress").size(), 2u);
  EXPECT_NE(LogsOf("progress")[1].find("no order of mission 7 within 2.0 s"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path_));
}

TEST(ProgressFileTest, RoundTripsAndReplacesWhole) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("furrow-progress-" + std::to_string(::getpid()) + ".json"))
                               .string();
  AgentProgress p;
  p.robot_id = "r1";
  p.mission_id = 42;
  p.dispatch_id = 7;
  p.path_hash = 0xfedcba9876543210ull;
  p.path_s_m = 12.5;
  p.last_seq = 99;
  p.steps = 500;
  p.mission_time_s = 10;
  p.progress = 0.25;
  p.paused = true;
  p.restart_count = 2;
  ASSERT_TRUE(WriteProgressFile(path, p).ok());
  p.last_seq = 100;
  ASSERT_TRUE(WriteProgressFile(path, p).ok());
  StatusOr<AgentProgress> read = ReadProgressFile(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->path_hash, p.path_hash);
  EXPECT_EQ(read->last_seq, 100);
  EXPECT_EQ(read->path_s_m, 12.5);
  EXPECT_TRUE(read->paused);
  EXPECT_EQ(read->restart_count, 2u);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  ASSERT_TRUE(RemoveProgressFile(path).ok());
  EXPECT_EQ(ReadProgressFile(path).status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(RemoveProgressFile(path).ok());  // none is fine
}

}  // namespace
}  // namespace furrow::agent
