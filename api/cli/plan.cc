// `furrow plan FIELD.json [...]`: plans a coverage mission for a field and writes it.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "api/codec.h"
#include "api/svg.h"
#include "cli_support.h"
#include "commands.h"
#include "engine/planner.h"

namespace furrow::cli {

namespace {

constexpr std::uintmax_t kMaxFieldFileBytes = 64u << 20;

// Thrown inside RunPlan only, caught there: bad input, with its one-line message.
struct BadInput {
  std::string message;
};

int Fail(int code, std::string message) {
  return cli::Fail("plan", code, std::move(message));
}

double ParsePositive(const std::string& flag, const std::string& text, const char* unit) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(value) || value <= 0) {
    throw BadInput{flag + ": expected a positive number of " + unit + ", got '" + text + "'"};
  }
  return value;
}

std::optional<double> ParseSweepAngle(const std::string& text) {
  if (text == "auto") return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(value)) {
    throw BadInput{"--sweep-angle: expected degrees or 'auto', got '" + text + "'"};
  }
  return value;
}

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw BadInput{"cannot read " + path + ": is a directory"};
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFieldFileBytes) {
    throw BadInput{"cannot read " + path + ": larger than 64 MiB"};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput{"cannot read " + path + ": " + std::strerror(errno)};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw BadInput{"cannot read " + path + ": read error"};
  return text.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw BadInput{"cannot write " + path + ": " + std::strerror(errno)};
  out << text;
  out.flush();
  if (!out) throw BadInput{"cannot write " + path + ": write error"};
}

std::string Fixed(double value, int decimals) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << value;
  return s.str();
}

void PrintSummary(const Mission& mission, std::ostream& out) {
  const MissionStats& st = mission.stats;
  double by_type[4] = {0, 0, 0, 0};
  for (const Segment& s : mission.segments) by_type[static_cast<int>(s.type)] += s.length_m;
  std::string order;
  for (int n : mission.order) order += (order.empty() ? "" : " ") + std::to_string(n);
  out << "field " << (mission.field_name.empty() ? "(unnamed)" : mission.field_name) << ": "
      << st.cells << " cells, order " << order << " (" << CellOrderName(mission.params.order)
      << "), sweep angle " << Fixed(mission.params.sweep_angle_deg.value_or(0), 1) << " deg\n";
  out << "path " << Fixed(st.path_length_m, 1) << " m: swath "
      << Fixed(by_type[static_cast<int>(SegmentType::kSwath)], 1) << " m, headland "
      << Fixed(by_type[static_cast<int>(SegmentType::kHeadland)], 1) << " m, turn "
      << Fixed(by_type[static_cast<int>(SegmentType::kTurn)], 1) << " m, transit "
      << Fixed(by_type[static_cast<int>(SegmentType::kTransit)], 1) << " m; working "
      << Fixed(st.working_length_m, 1) << " m; " << st.turns << " turns\n";
  out << "coverage " << Fixed(100 * st.coverage_ratio, 2) << " %, overlap "
      << Fixed(100 * st.overlap_ratio, 2) << " %\n";
  out << "planned duration " << Fixed(st.planned_duration_s, 1) << " s ("
      << Fixed(st.planned_duration_s / 60, 1) << " min), planning " << Fixed(st.planning_ms, 2)
      << " ms\n";
  out << "non-working distance: paper walk " << Fixed(st.non_working_paper_m, 1) << " m, ga "
      << (st.non_working_ga_m > 0 ? Fixed(st.non_working_ga_m, 1) + " m" : std::string("not run"))
      << "\n";
}

// The plan parameters with the robot of a JSON file, decoded as a request's `robot` object (the
// same rules and messages, pointers from /robot).
PlanParams ReadRobot(const std::string& path) {
  api::ApiResult<nlohmann::json> doc = api::ParseJson(ReadFile(path));
  if (!doc.ok()) throw BadInput{path + ": " + doc.error().ToString()};
  api::ApiResult<PlanParams> params = api::PlanParamsFromJson(nlohmann::json{{"robot", *doc}});
  if (!params.ok()) throw BadInput{path + ": " + params.error().ToString()};
  return *params;
}

}  // namespace

int RunPlan(const std::vector<std::string>& args) {
  CLI::App app{"Plan a full-coverage mission for a field.", "furrow plan"};
  std::string field_path, swath_width, sweep_angle, order, seed, min_turn_radius, out_path,
      svg_path, robot_path;
  bool print_json = false;
  app.add_option("FIELD", field_path, "field JSON file")->required();
  auto* swath_opt = app.add_option("--swath-width", swath_width, "working width, m");
  auto* angle_opt = app.add_option("--sweep-angle", sweep_angle, "swath direction, deg, or auto");
  auto* order_opt = app.add_option("--order", order, "cell order: paper or ga (default ga)");
  auto* seed_opt = app.add_option("--seed", seed, "GA seed, integer >= 0");
  auto* radius_opt =
      app.add_option("--min-turn-radius", min_turn_radius, "robot's minimum turning radius, m");
  app.add_option("--robot", robot_path,
                 "robot JSON file: the mission request's robot object (docs/robot.md)");
  app.add_option("--out", out_path, "write the mission JSON here");
  app.add_option("--svg", svg_path, "write an SVG drawing here");
  app.add_flag("--json", print_json, "print the mission JSON instead of a summary");

  if (std::optional<int> rc = ParseArgs(app, "plan", args)) return *rc;

  try {
    PlanParams params;
    if (!robot_path.empty()) params = ReadRobot(robot_path);
    if (swath_opt->count() > 0)
      params.swath_width_m = ParsePositive("--swath-width", swath_width, "metres");
    if (angle_opt->count() > 0) params.sweep_angle_deg = ParseSweepAngle(sweep_angle);
    if (order_opt->count() > 0) {
      if (order == "paper") {
        params.order = CellOrderMethod::kPaper;
      } else if (order == "ga") {
        params.order = CellOrderMethod::kGa;
      } else {
        throw BadInput{"--order: expected 'paper' or 'ga', got '" + order + "'"};
      }
    }
    if (seed_opt->count() > 0) {
      const std::optional<std::uint64_t> value = ParseSeed(seed);
      if (!value) throw BadInput{"--seed: expected a non-negative integer, got '" + seed + "'"};
      params.seed = *value;
    }
    if (radius_opt->count() > 0) {
      params.robot.min_turn_radius_m =
          ParsePositive("--min-turn-radius", min_turn_radius, "metres");
    }

    const std::string text = ReadFile(field_path);
    api::ApiResult<nlohmann::json> doc = api::ParseJson(text);
    if (!doc.ok()) throw BadInput{field_path + ": " + doc.error().ToString()};
    api::ApiResult<Field> field = api::FieldFromJson(*doc);
    if (!field.ok()) throw BadInput{field_path + ": " + field.error().ToString()};

    StatusOr<Mission> mission = Plan(*field, params);
    if (!mission.ok()) {
      const StatusCode code = mission.status().code();
      // A work limit is the request's fault too (the API answers 422): rc 2, as bad input.
      const bool bad_input = code == StatusCode::kInvalidArgument ||
                             code == StatusCode::kOutOfRange ||
                             code == StatusCode::kResourceExhausted;
      std::string message = mission.status().message();
      std::replace(message.begin(), message.end(), '\n', ' ');
      return Fail(bad_input ? 2 : 1,
                  bad_input ? message : "planner failed: " + mission.status().ToString());
    }

    api::MissionJsonOptions json_options;
    json_options.field = &*field;
    std::string mission_json;
    if (!out_path.empty() || print_json) {
      mission_json = api::MissionToJson(*mission, json_options)
                         .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                     "\n";
    }
    if (!out_path.empty()) WriteFile(out_path, mission_json);
    if (!svg_path.empty()) WriteFile(svg_path, api::RenderMissionSvg(*mission, *field));
    if (print_json) {
      std::cout << mission_json;
    } else {
      PrintSummary(*mission, std::cout);
      if (!out_path.empty()) std::cout << "wrote " << out_path << "\n";
      if (!svg_path.empty()) std::cout << "wrote " << svg_path << "\n";
    }
    std::cout.flush();
    return 0;
  } catch (const BadInput& e) {
    return Fail(2, e.message);
  } catch (const std::exception& e) {
    return Fail(1, std::string("internal error: ") + e.what());
  }
}

}  // namespace furrow::cli
