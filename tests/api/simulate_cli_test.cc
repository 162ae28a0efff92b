// Runs the real `furrow` binary (FURROW_CLI) for `furrow simulate` and `furrow experiment`:
// exit codes, stderr, the JSON summaries, the CSVs and the experiment's files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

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

std::string Q(const fs::path& p) {
  return ShellQuote(p.string());
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
  return fields;
}

// The columns `furrow simulate --csv` documents (api/cli/simulate.cc, RunCsv).
const char kCsvHeader[] =
    "t_s,x_m,y_m,theta_rad,v_mps,w_radps,ref_x_m,ref_y_m,lateral_m,heading_rad,segment_type,"
    "case_drive,case_steer,u_drive,u_steer";

class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / ("furrow_" + std::string(info->test_suite_name()) +
                                             "_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Runs `furrow ARGS` (ARGS already shell-quoted as needed) in directory `cwd`, or in the
  // test's directory if `cwd` is empty.
  RunResult Run(const std::string& args, const fs::path& cwd = {}) {
    return RunCaptured(
        "cd " + Q(cwd.empty() ? dir_ : cwd) + " && " + ShellQuote(FURROW_CLI) + " " + args, dir_);
  }

  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  static fs::path SourceDir() { return fs::path(FURROW_SOURCE_DIR); }
  static fs::path PaperField() { return SourceDir() / "deploy/examples/paper-field.json"; }

  // Plans the paper field with `furrow plan --out` into the test's directory.
  fs::path PlanPaperMission() {
    const fs::path mission = dir_ / "MISSION.json";
    const RunResult r = Run("plan " + Q(PaperField()) + " --out " + Q(mission));
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(fs::exists(mission));
    return mission;
  }

  fs::path dir_;
};

using SimulateCliTest = CliFixture;
using ExperimentCliTest = CliFixture;

// ---- furrow simulate -------------------------------------------------------------------------

TEST_F(SimulateCliTest, JsonSummaryOfAPidRun) {
  const fs::path mission_path = PlanPaperMission();
  const RunResult r = Run("simulate " + Q(mission_path) + " --controller pid --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;

  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  ASSERT_TRUE(j.is_object()) << r.out;
  for (const char* key :
       {"outcome", "planned_length_m", "tracked_length_m", "run_time_s", "lateral_m",
        "lateral_straights_m", "lateral_turns_m", "heading_rad", "heading_straights_rad",
        "heading_turns_rad", "actuator_saturation_share", "law_saturation_share", "settling_mean_m",
        "settling_max_m", "turns_left", "controller", "plant", "seed"}) {
    EXPECT_TRUE(j.contains(key)) << key << "\n" << r.out;
  }
  EXPECT_EQ(j.value("controller", ""), "pid");
  EXPECT_EQ(j.value("plant", ""), "bicycle");
  EXPECT_EQ(j.value("seed", -1), 1);
  EXPECT_EQ(j.value("outcome", ""), "reached_end");

  // The planned length is the mission's.
  ApiResult<nlohmann::json> doc = ParseJson(Slurp(mission_path));
  ASSERT_TRUE(doc.ok()) << doc.error().ToString();
  ApiResult<Mission> mission = MissionFromJson(*doc);
  ASSERT_TRUE(mission.ok()) << mission.error().ToString();
  ASSERT_FALSE(mission->path.empty());
  const double planned = j.value("planned_length_m", 0.0);
  EXPECT_NEAR(planned, mission->path.back().s_m, 1e-6 * planned);

  const double tracked = j.value("tracked_length_m", 0.0);
  EXPECT_GT(tracked, 0);
  EXPECT_GT(tracked, 0.5 * planned);
  EXPECT_LT(tracked, 2 * planned);
  EXPECT_GT(j.value("run_time_s", 0.0), 0);

  for (const char* stats : {"lateral_m", "lateral_straights_m", "lateral_turns_m", "heading_rad",
                            "heading_straights_rad", "heading_turns_rad"}) {
    ASSERT_TRUE(j.contains(stats) && j[stats].is_object()) << stats;
    const nlohmann::json& s = j[stats];
    for (const char* key : {"rms", "p95", "max", "samples"}) {
      EXPECT_TRUE(s.contains(key)) << stats << "." << key;
    }
    const double rms = s.value("rms", -1.0), p95 = s.value("p95", -1.0), max = s.value("max", -1.0);
    EXPECT_GE(rms, 0) << stats;
    EXPECT_GE(p95, 0) << stats;
    EXPECT_GE(max, p95) << stats;
    EXPECT_GE(max, rms) << stats;
    EXPECT_GT(s.value("samples", 0), 0) << stats;
  }
  for (const char* share : {"actuator_saturation_share", "law_saturation_share"}) {
    EXPECT_GE(j.value(share, -1.0), 0) << share;
    EXPECT_LE(j.value(share, 2.0), 1) << share;
  }
  EXPECT_GT(j.value("turns_left", 0), 0);
}

// Without options: furrow-agent's controller on the paper's car-like robot, and the tracked
// body's closest approach to the field's walls (the mission file carries the field).
TEST_F(SimulateCliTest, DefaultsAreTheAgentsControllerOnTheCarLikePlant) {
  const fs::path mission = PlanPaperMission();
  const RunResult r = Run("simulate " + Q(mission) + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_EQ(j.value("controller", ""), "tuned-law+ff-pi");
  EXPECT_EQ(j.value("plant", ""), "bicycle");
  ASSERT_TRUE(j["clearance"].is_object()) << r.out;
  EXPECT_TRUE(j["clearance"]["min_clearance_m"].is_number());
  EXPECT_EQ(j["clearance"]["incursion"], j["clearance"]["min_clearance_m"].get<double>() < 0);
}

TEST_F(SimulateCliTest, TextSummaryByDefault) {
  const fs::path mission = PlanPaperMission();
  const RunResult r = Run("simulate " + Q(mission) + " --controller pid");
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* word :
       {"controller pid", "plant bicycle", "seed 1", "planned", "tracked", "run time",
        "lateral error", "heading error", "saturation", "closest approach of the body"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r.out;
  }
}

TEST_F(SimulateCliTest, CsvHasTheDocumentedColumns) {
  const fs::path mission = PlanPaperMission();
  const fs::path csv = dir_ / "run.csv";
  const RunResult r =
      Run("simulate " + Q(mission) + " --controller improved-pid --plant unicycle --csv " + Q(csv) +
          " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  ASSERT_TRUE(fs::exists(csv));

  const std::vector<std::string> lines = SplitLines(Slurp(csv));
  ASSERT_GT(lines.size(), 1000u);
  EXPECT_EQ(lines[0], kCsvHeader);
  const size_t columns = SplitCommas(kCsvHeader).size();

  const std::set<std::string> segment_types = {"swath", "turn", "transit", "headland"};
  std::set<std::string> seen_types;
  std::set<int> seen_cases;
  double last_t = -1;
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = SplitCommas(lines[i]);
    ASSERT_EQ(f.size(), columns) << "row " << i << ": " << lines[i];
    const double t = std::stod(f[0]);
    ASSERT_GT(t, last_t) << "row " << i;
    last_t = t;
    for (size_t c : {1, 2, 3, 4, 5, 6, 7, 8, 9, 13, 14}) {
      ASSERT_TRUE(std::isfinite(std::stod(f[c]))) << "row " << i << " column " << c;
    }
    ASSERT_EQ(segment_types.count(f[10]), 1u) << "row " << i << ": " << f[10];
    seen_types.insert(f[10]);
    seen_cases.insert(std::stoi(f[11]));
    seen_cases.insert(std::stoi(f[12]));
  }
  EXPECT_EQ(seen_types.count("swath"), 1u);
  EXPECT_EQ(seen_types.count("turn"), 1u);
  // The switching PID picks more than one case.
  EXPECT_GT(seen_cases.size(), 2u);
  // The run lasts as long as the CSV.
  EXPECT_NEAR(last_t, j.value("run_time_s", 0.0), 0.1);
}

TEST_F(SimulateCliTest, SameSeedSameRunOtherSeedOtherRun) {
  const fs::path mission = PlanPaperMission();
  const std::string base = "simulate " + Q(mission) + " --controller pid --json --seed ";
  const RunResult a = Run(base + "7 --csv " + Q(dir_ / "a.csv"));
  const RunResult b = Run(base + "7 --csv " + Q(dir_ / "b.csv"));
  const RunResult c = Run(base + "8");
  ASSERT_EQ(a.rc, 0) << a.err;
  ASSERT_EQ(b.rc, 0) << b.err;
  ASSERT_EQ(c.rc, 0) << c.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(Slurp(dir_ / "a.csv"), Slurp(dir_ / "b.csv"));
  EXPECT_NE(a.out, c.out);

  const nlohmann::json ja = nlohmann::json::parse(a.out, nullptr, false);
  const nlohmann::json jc = nlohmann::json::parse(c.out, nullptr, false);
  ASSERT_FALSE(ja.is_discarded());
  ASSERT_FALSE(jc.is_discarded());
  EXPECT_EQ(ja.value("seed", 0), 7);
  EXPECT_EQ(jc.value("seed", 0), 8);
  // The noise differs, not only the echoed seed.
  nlohmann::json ja_without_seed = ja, jc_without_seed = jc;
  ja_without_seed.erase("seed");
  jc_without_seed.erase("seed");
  EXPECT_NE(ja_without_seed, jc_without_seed);
}

TEST_F(SimulateCliTest, BicyclePlant) {
  const fs::path mission = PlanPaperMission();
  const RunResult r =
      Run("simulate " + Q(mission) + " --controller stanley --plant bicycle --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j.value("plant", ""), "bicycle");
  EXPECT_EQ(j.value("controller", ""), "stanley");
  EXPECT_GT(j.value("tracked_length_m", 0.0), 0);
}

TEST_F(SimulateCliTest, MissingMissionFile) {
  const RunResult r = Run("simulate " + Q(dir_ / "nope.json") + " --controller pid");
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos) << r.err;
}

TEST_F(SimulateCliTest, MissingMissionArgument) {
  ExpectBadInput(Run("simulate --controller pid"));
}

TEST_F(SimulateCliTest, InvalidJsonMission) {
  const fs::path p = Write("bad.json", "{\"segments\": [\n{");
  const RunResult r = Run("simulate " + Q(p) + " --controller pid");
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("invalid JSON"), std::string::npos) << r.err;
}

TEST_F(SimulateCliTest, JsonThatIsNotAMission) {
  ExpectBadInput(Run("simulate " + Q(Write("empty.json", "{}")) + " --controller pid"));
  // A field is not a mission.
  ExpectBadInput(Run("simulate " + Q(PaperField()) + " --controller pid"));
}

TEST_F(SimulateCliTest, UnknownController) {
  const fs::path mission = PlanPaperMission();
  const RunResult r = Run("simulate " + Q(mission) + " --controller bang-bang");
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("bang-bang"), std::string::npos) << r.err;
}

TEST_F(SimulateCliTest, UnknownPlant) {
  const fs::path mission = PlanPaperMission();
  const RunResult r = Run("simulate " + Q(mission) + " --controller pid --plant hovercraft");
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("hovercraft"), std::string::npos) << r.err;
}

TEST_F(SimulateCliTest, BadSeedAndUnknownFlag) {
  const fs::path mission = PlanPaperMission();
  ExpectBadInput(Run("simulate " + Q(mission) + " --seed=-1"));
  ExpectBadInput(Run("simulate " + Q(mission) + " --seed abc"));
  ExpectBadInput(Run("simulate " + Q(mission) + " --bogus"));
}

TEST_F(SimulateCliTest, UnwritableCsv) {
  const fs::path mission = PlanPaperMission();
  ExpectBadInput(Run("simulate " + Q(mission) + " --controller pid --csv " +
                     Q(dir_ / "no" / "such" / "dir.csv")));
}

// ---- furrow experiment -----------------------------------------------------------------------

TEST_F(ExperimentCliTest, UnknownExperiment) {
  const RunResult r = Run("experiment harvest --out " + Q(dir_ / "out"));
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("harvest"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(ExperimentCliTest, PaperWithoutOut) {
  const RunResult r = Run("experiment paper --seeds 1", SourceDir());
  ExpectBadInput(r);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

TEST_F(ExperimentCliTest, BadSeeds) {
  ExpectBadInput(Run("experiment paper --seeds 0 --out " + Q(dir_ / "out"), SourceDir()));
  ExpectBadInput(Run("experiment paper --seeds many --out " + Q(dir_ / "out"), SourceDir()));
}

// Runs from the repository root: the default --field is deploy/examples/paper-field.json.
TEST_F(ExperimentCliTest, PaperWritesTheTableTheSummaryAndTheFigures) {
  const fs::path out = dir_ / "paper";
  const RunResult r = Run("experiment paper --out " + Q(out) + " --seeds 1 --json", SourceDir());
  ASSERT_EQ(r.rc, 0) << r.err;

  for (const char* name : {"table.md", "summary.json", "fig7.svg", "fig8.svg"}) {
    EXPECT_TRUE(fs::is_regular_file(out / name)) << name;
  }
  EXPECT_EQ(Slurp(out / "fig7.svg").rfind("<svg", 0), 0u);
  EXPECT_EQ(Slurp(out / "fig8.svg").rfind("<svg", 0), 0u);

  const std::string table = Slurp(out / "table.md");
  EXPECT_NE(table.find("| controller |"), std::string::npos) << table;
  EXPECT_NE(table.find("| pid |"), std::string::npos) << table;
  EXPECT_NE(table.find("| improved-pid |"), std::string::npos) << table;

  const std::string summary_text = Slurp(out / "summary.json");
  // --json prints summary.json.
  EXPECT_EQ(r.out, summary_text);
  const nlohmann::json s = nlohmann::json::parse(summary_text, nullptr, false);
  ASSERT_FALSE(s.is_discarded()) << summary_text;
  ASSERT_TRUE(s.contains("planned_length_m"));
  const double planned = s.value("planned_length_m", 0.0);
  EXPECT_GT(planned, 0);
  ASSERT_TRUE(s.contains("controllers") && s["controllers"].is_object());
  const nlohmann::json& controllers = s["controllers"];
  for (const char* name : {"pid", "improved-pid"}) {
    EXPECT_TRUE(controllers.contains(name)) << name;
  }
  for (const auto& [name, c] : controllers.items()) {
    for (const char* key :
         {"tracked_length_m", "run_time_s", "rms_lateral_m", "rms_lateral_turns_m",
          "rms_lateral_straights_m", "max_lateral_m", "rms_heading_rad"}) {
      ASSERT_TRUE(c.contains(key) && c[key].is_number()) << name << "." << key;
      EXPECT_TRUE(std::isfinite(c[key].get<double>())) << name << "." << key;
      EXPECT_GE(c[key].get<double>(), 0) << name << "." << key;
    }
    EXPECT_GT(c["tracked_length_m"].get<double>(), 0.5 * planned) << name;
    EXPECT_GT(c["run_time_s"].get<double>(), 0) << name;
    EXPECT_GE(c["max_lateral_m"].get<double>(), c["rms_lateral_m"].get<double>()) << name;
    // The table has a row per controller of the summary.
    EXPECT_NE(table.find("| " + name + " |"), std::string::npos) << name;
    // And a per-run CSV with the documented columns.
    const fs::path csv = out / "runs" / (name + "-seed1.csv");
    ASSERT_TRUE(fs::is_regular_file(csv)) << csv;
    const std::vector<std::string> lines = SplitLines(Slurp(csv));
    ASSERT_GT(lines.size(), 100u) << csv;
    EXPECT_EQ(lines[0], kCsvHeader) << csv;
  }
}

}  // namespace
}  // namespace furrow::api
