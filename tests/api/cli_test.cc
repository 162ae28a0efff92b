// Runs the real `furrow` binary (FURROW_CLI) and checks exit codes, stderr and outputs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "api/cli_runner.h"
#include "api/codec.h"

namespace furrow::api {
namespace {

namespace fs = std::filesystem;
using testing::ExpectBadInput;
using testing::RunCaptured;
using testing::RunResult;
using testing::ShellQuote;
using testing::Slurp;

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("furrow_cli_test_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Runs `furrow ARGS` (ARGS already shell-quoted as needed).
  RunResult Run(const std::string& args) {
    return RunCaptured(ShellQuote(FURROW_CLI) + " " + args, dir_);
  }

  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  static std::string PaperField() {
    return std::string(FURROW_SOURCE_DIR) + "/deploy/examples/paper-field.json";
  }

  fs::path dir_;
};

TEST_F(CliTest, NoCommandIsUsageError) {
  EXPECT_EQ(Run("").rc, 2);
}

TEST_F(CliTest, UnknownCommandIsUsageError) {
  const RunResult r = Run("harvest");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("harvest"), std::string::npos);
}

TEST_F(CliTest, PlanHelp) {
  const RunResult r = Run("plan --help");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("--swath-width"), std::string::npos);
}

TEST_F(CliTest, MissingFieldArgument) {
  ExpectBadInput(Run("plan"));
}

TEST_F(CliTest, MissingFile) {
  const RunResult r = Run("plan " + ShellQuote((dir_ / "nope.json").string()));
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos);
}

TEST_F(CliTest, DirectoryInsteadOfFile) {
  ExpectBadInput(Run("plan " + ShellQuote(dir_.string())));
}

TEST_F(CliTest, InvalidJson) {
  const fs::path p = Write("bad.json", "{\"boundary\": [[0,0],\n[1,");
  const RunResult r = Run("plan " + ShellQuote(p.string()));
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("invalid JSON"), std::string::npos);
}

TEST_F(CliTest, StructuralErrorNamesThePointer) {
  const fs::path p = Write("bad.json", R"({"boundary": [[0,0],[10,0,1],[10,10],[0,10]]})");
  const RunResult r = Run("plan " + ShellQuote(p.string()));
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("/boundary/1"), std::string::npos) << r.err;
}

TEST_F(CliTest, SelfIntersectingBoundary) {
  const fs::path p = Write("bowtie.json", R"({"boundary": [[0,0],[10,10],[10,0],[0,10]]})");
  const RunResult r = Run("plan " + ShellQuote(p.string()));
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("/boundary"), std::string::npos) << r.err;
}

TEST_F(CliTest, BadFlagValues) {
  const std::string field = ShellQuote(PaperField());
  ExpectBadInput(Run("plan " + field + " --swath-width abc"));
  ExpectBadInput(Run("plan " + field + " --swath-width 0"));
  ExpectBadInput(Run("plan " + field + " --sweep-angle sideways"));
  ExpectBadInput(Run("plan " + field + " --order greedy"));
  ExpectBadInput(Run("plan " + field + " --seed=-1"));
  ExpectBadInput(Run("plan " + field + " --seed 1.5"));
  ExpectBadInput(Run("plan " + field + " --min-turn-radius -0.1"));
  ExpectBadInput(Run("plan " + field + " --bogus"));
}

TEST_F(CliTest, UnwritableOutput) {
  ExpectBadInput(Run("plan " + ShellQuote(PaperField()) + " --out " +
                     ShellQuote((dir_ / "no" / "such" / "dir.json").string())));
}

// Needs the planner (furrow::Plan): its kInvalidArgument maps to exit code 2.
TEST_F(CliTest, FieldNarrowerThanTheSwathIsBadInput) {
  const fs::path p = Write("tiny.json", R"({"boundary": [[0,0],[0.2,0],[0.2,0.2],[0,0.2]]})");
  ExpectBadInput(Run("plan " + ShellQuote(p.string())));
}

// --robot FILE: the request's robot object, decoded by the same rules; each bad member is rc 2
// with its pointer; the margin that does not fit across the field is the planner's rc 2.
TEST_F(CliTest, RobotFileRulesAreBadInput) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"kinematics": "tracked"})", "/robot/kinematics"},
      {R"({"footprint": [[0.05,-0.15],[0.35,-0.15],[0.35,0.15],[0.05,0.15]]})",
       "/robot/footprint: robot footprint does not contain the reference point"},
      {R"({"footprint": [[-0.05,-0.15],[0.35,0.15],[0.35,-0.15],[-0.05,0.15]]})",
       "self-intersection"},
      {R"({"width_m": "wide"})", "/robot/width_m"},
      {R"({"clearance_m": 8})", "robot clearance_m: the robot with its margin"},
      {R"([1, 2])", "robot must be a JSON object"},
  };
  for (const auto& [robot, message] : cases) {
    SCOPED_TRACE(robot);
    const fs::path file = Write("robot.json", robot);
    const RunResult r =
        Run("plan " + ShellQuote(PaperField()) + " --robot " + ShellQuote(file.string()));
    ExpectBadInput(r);
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
}

// A hopeless turning radius is refused by the planner's work estimate: the request's fault.
TEST_F(CliTest, AHopelessTurningRadiusIsBadInputNamingTheLimit) {
  const RunResult r = Run("plan " + ShellQuote(PaperField()) + " --min-turn-radius 1e6");
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("headland coverage needs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(limit 5000000)"), std::string::npos) << r.err;
}

TEST_F(CliTest, RobotFilePlansWithItsRobot) {
  const fs::path file =
      Write("robot.json", R"({"kinematics": "differential", "clearance_m": 0.1})");
  const RunResult r =
      Run("plan " + ShellQuote(PaperField()) + " --json --robot " + ShellQuote(file.string()));
  ASSERT_EQ(r.rc, 0) << r.err;
  ApiResult<nlohmann::json> doc = ParseJson(r.out);
  ASSERT_TRUE(doc.ok()) << doc.error().ToString();
  EXPECT_EQ((*doc)["params"]["robot"]["kinematics"], "differential");
  EXPECT_EQ((*doc)["params"]["robot"]["clearance_m"], 0.1);
}

// Needs the planner (furrow::Plan).
TEST_F(CliTest, PlansThePaperField) {
  const fs::path out = dir_ / "mission.json", svg = dir_ / "mission.svg";
  const RunResult r = Run("plan " + ShellQuote(PaperField()) + " --out " +
                          ShellQuote(out.string()) + " --svg " + ShellQuote(svg.string()));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  for (const char* word : {"cells", "order", "swath", "turn", "transit", "turns", "coverage",
                           "overlap", "planned duration", "planning", "paper walk", "ga"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r.out;
  }

  ApiResult<nlohmann::json> doc = ParseJson(Slurp(out));
  ASSERT_TRUE(doc.ok()) << doc.error().ToString();
  ApiResult<Mission> mission = MissionFromJson(*doc);
  ASSERT_TRUE(mission.ok()) << mission.error().ToString();
  EXPECT_EQ(mission->field_name, "paper-field");
  EXPECT_FALSE(mission->segments.empty());
  EXPECT_FALSE(mission->path.empty());
  EXPECT_EQ((*doc)["path"].size(), mission->path.size());
  EXPECT_GT(mission->stats.cells, 0);
  EXPECT_TRUE(doc->contains("field"));

  ASSERT_TRUE(fs::exists(svg));
  EXPECT_EQ(Slurp(svg).rfind("<svg", 0), 0u);
}

// Needs the planner (furrow::Plan).
TEST_F(CliTest, JsonFlagPrintsTheMission) {
  const RunResult r =
      Run("plan " + ShellQuote(PaperField()) + " --json --order paper --seed 3 --sweep-angle 0");
  ASSERT_EQ(r.rc, 0) << r.err;
  ApiResult<nlohmann::json> doc = ParseJson(r.out);
  ASSERT_TRUE(doc.ok()) << doc.error().ToString();
  EXPECT_EQ((*doc)["params"]["order"], "paper");
  EXPECT_EQ((*doc)["params"]["seed"], 3);
  EXPECT_TRUE(MissionFromJson(*doc).ok());
}

}  // namespace
}  // namespace furrow::api
