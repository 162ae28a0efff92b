// `furrow simulate MISSION.json`: drives one mission with the tracking engine and prints the
// run's metrics. Also home of the run formatting (per-sample CSV) that `furrow experiment`
// shares (declared there); the metrics JSON is api::RunMetricsToJson().
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "api/codec.h"
#include "cli_support.h"
#include "commands.h"
#include "engine/body_clearance.h"
#include "engine/metrics.h"
#include "engine/simulation.h"
#include "engine/tracker.h"

namespace furrow::cli {

// ---- Shared with experiment.cc -------------------------------------------------------------

StatusOr<std::string> ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument("cannot read " + path + ": " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::InvalidArgument("cannot read " + path + ": read error");
  return text.str();
}

Status WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return Status::InvalidArgument("cannot write " + path + ": " + std::strerror(errno));
  return Status::Ok();
}

std::string RunCsv(const Mission& mission, const SimulationResult& run, int every) {
  std::string out =
      "t_s,x_m,y_m,theta_rad,v_mps,w_radps,ref_x_m,ref_y_m,lateral_m,heading_rad,segment_type,"
      "case_drive,case_steer,u_drive,u_steer\n";
  out.reserve(out.size() + run.samples.size() * 120);
  char line[320];
  for (size_t i = 0; i < run.samples.size(); i += static_cast<size_t>(std::max(every, 1))) {
    const SimSample& s = run.samples[i];
    const int n = std::snprintf(
        line, sizeof line, "%.2f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%s,%d,%d,%.4f,%.4f\n",
        s.t_s, s.pose.x_m, s.pose.y_m, s.pose.theta_rad, s.speed_mps, s.angular_speed_radps,
        s.ref_position.x(), s.ref_position.y(), s.lateral_error_m, s.heading_error_rad,
        SegmentTypeName(mission.segments[s.segment].type), s.case_drive, s.case_steer, s.u.drive,
        s.u.steer);
    out.append(line, static_cast<size_t>(std::max(0, std::min(n, int(sizeof line) - 1))));
  }
  return out;
}

// ---- furrow simulate -----------------------------------------------------------------------

namespace {

int Fail(int code, std::string message) {
  return cli::Fail("simulate", code, std::move(message));
}

void PrintSummary(const std::string& controller, const SimulationConfig& config,
                  const RunMetrics& m, std::ostream& out) {
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "controller %s, plant %s, seed %llu: %s\n"
      "length: planned %.2f m, tracked %.2f m (%+.2f%%); run time %.1f s\n"
      "lateral error (m)   rms %.4f  p95 %.4f  max %.4f\n"
      "  straights         rms %.4f  p95 %.4f  max %.4f\n"
      "  turns             rms %.4f  p95 %.4f  max %.4f\n"
      "heading error (rad) rms %.4f  (straights %.4f, turns %.4f)\n"
      "saturation: actuators %.1f%% of samples, control law %.1f%%\n"
      "settling after turns (|e| < 5 cm): mean %.2f m, max %.2f m over %zu turns\n",
      controller.c_str(), PlantKindName(config.plant.kind),
      static_cast<unsigned long long>(config.seed), RunOutcomeName(m.outcome), m.planned_length_m,
      m.tracked_length_m,
      m.planned_length_m > 0 ? 100 * (m.tracked_length_m - m.planned_length_m) / m.planned_length_m
                             : 0.0,
      m.run_time_s, m.lateral.rms, m.lateral.p95, m.lateral.max, m.lateral_straights.rms,
      m.lateral_straights.p95, m.lateral_straights.max, m.lateral_turns.rms, m.lateral_turns.p95,
      m.lateral_turns.max, m.heading.rms, m.heading_straights.rms, m.heading_turns.rms,
      100 * m.actuator_saturation_share, 100 * m.law_saturation_share, m.mean_settling_m,
      m.max_settling_m, m.settling_distances_m.size());
  out << buf;
}

// The tracked body's clearance against the field the mission document carries (furrow plan
// writes it), none without one.
std::optional<BodyClearance> TrackedClearance(const nlohmann::json& document,
                                              const Mission& mission, const SimulationResult& run) {
  const auto field_json = document.find("field");
  if (field_json == document.end()) return std::nullopt;
  const api::ApiResult<Field> field = api::FieldFromJson(*field_json);
  if (!field.ok()) return std::nullopt;
  const StatusOr<ValidField> valid = ValidateField(*field);
  if (!valid.ok()) return std::nullopt;
  return MeasureBodyClearance(valid->free_space, mission.params.robot.Outline(),
                              BodyPosesOfRun(run));
}

void PrintClearance(const BodyClearance& c, std::ostream& out) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "closest approach of the body to the boundary or an obstacle: %.3f m at t %.1f s, "
                "(%.2f, %.2f)%s\n",
                c.min_clearance_m, c.t_s, c.where.x(), c.where.y(),
                c.min_clearance_m < 0 ? " (INSIDE: incursion)" : "");
  out << buf;
  if (c.min_clearance_m < 0) {
    std::snprintf(buf, sizeof buf, "body outside the free area: %.3f m2\n", c.area_outside_m2);
    out << buf;
  }
}

}  // namespace

int RunSimulate(const std::vector<std::string>& args) {
  CLI::App app{"Drive a planned mission with the tracking engine in simulation.",
               "furrow simulate"};
  // The agent's controller by default, and the plant of the mission's robot (bicycle for a car).
  std::string mission_path, controller = kDefaultControllerName, plant, csv_path, seed = "1";
  bool print_json = false;
  app.add_option("MISSION", mission_path, "mission JSON file (from furrow plan --out)")->required();
  app.add_option("--controller", controller,
                 "pid | improved-pid | improved-pid-filtered | ideal | pure-pursuit | stanley "
                 "| PATH+LOOP (default " +
                     controller + ", furrow-agent's)");
  app.add_option("--plant", plant,
                 "unicycle | bicycle (default: the mission robot's, bicycle for kinematics car, "
                 "unicycle for differential)");
  app.add_option("--seed", seed, "sensor noise seed, integer >= 0 (default 1)");
  app.add_option("--csv", csv_path, "write the per-sample CSV here");
  app.add_flag("--json", print_json, "print the metrics as JSON");
  if (std::optional<int> rc = ParseArgs(app, "simulate", args)) return *rc;

  try {
    SimulationConfig config;
    const std::optional<std::uint64_t> seed_value = ParseSeed(seed);
    if (!seed_value) return Fail(2, "--seed: expected a non-negative integer, got '" + seed + "'");
    config.seed = *seed_value;
    StatusOr<ControllerSpec> spec = ParseController(controller);
    if (!spec.ok()) return Fail(2, "--controller: " + spec.status().message());
    config.controller = *spec;
    std::optional<PlantKind> plant_kind;
    if (!plant.empty()) {
      StatusOr<PlantKind> kind = ParsePlantKind(plant);
      if (!kind.ok()) return Fail(2, "--plant: " + kind.status().message());
      plant_kind = *kind;
    }

    StatusOr<std::string> text = ReadTextFile(mission_path);
    if (!text.ok()) return Fail(2, text.status().message());
    api::ApiResult<nlohmann::json> doc = api::ParseJson(*text);
    if (!doc.ok()) return Fail(2, mission_path + ": " + doc.error().ToString());
    api::ApiResult<Mission> mission = api::MissionFromJson(*doc);
    if (!mission.ok()) return Fail(2, mission_path + ": " + mission.error().ToString());
    const RobotParams& robot = mission->params.robot;
    config.plant.kind = plant_kind.value_or(PlantForRobot(robot));
    // The mission's robot bounds the law and the Stanley geometry.
    config = ConfigForRobot(config, robot);

    StatusOr<SimulationResult> run = Simulate(*mission, config);
    if (!run.ok()) {
      const bool bad_input = run.status().code() == StatusCode::kInvalidArgument;
      return Fail(bad_input ? 2 : 1, run.status().message());
    }
    const RunMetrics metrics = ComputeMetrics(*mission, *run);
    const std::optional<BodyClearance> clearance = TrackedClearance(*doc, *mission, *run);
    if (!csv_path.empty()) {
      if (Status s = WriteTextFile(csv_path, RunCsv(*mission, *run, 1)); !s.ok()) {
        return Fail(2, s.message());
      }
    }
    if (print_json) {
      nlohmann::json j = api::RunMetricsToJson(metrics);
      j["controller"] = ControllerName(config.controller);
      j["plant"] = PlantKindName(config.plant.kind);
      j["seed"] = config.seed;
      j["clearance"] = clearance ? api::BodyClearanceToJson(*clearance) : nlohmann::json();
      std::cout << j.dump(2) << "\n";
    } else {
      PrintSummary(ControllerName(config.controller), config, metrics, std::cout);
      if (clearance) PrintClearance(*clearance, std::cout);
      if (!csv_path.empty()) std::cout << "wrote " << csv_path << "\n";
    }
    std::cout.flush();
    return 0;
  } catch (const std::exception& e) {
    return Fail(1, std::string("internal error: ") + e.what());
  }
}

}  // namespace furrow::cli
