// `furrow experiment paper --out DIR`: the paper's tracking experiment (Tab. 1, Figs. 7 and 8)
// rerun in simulation: plans the paper's field, drives the mission with every controller over
// N sensor-noise seeds on the car-like plant, and writes DIR/table.md, DIR/summary.json,
// DIR/fig7.svg, DIR/fig8.svg and DIR/runs/<controller>-seed<N>.csv.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "api/codec.h"
#include "cli_support.h"
#include "commands.h"
#include "engine/metrics.h"
#include "engine/planner.h"
#include "engine/simulation.h"

namespace furrow::cli {

// Defined in simulate.cc.
StatusOr<std::string> ReadTextFile(const std::string& path);
Status WriteTextFile(const std::string& path, const std::string& text);
std::string RunCsv(const Mission& mission, const SimulationResult& run, int every);

namespace {

// The controllers of the experiment, in table order; the first two are the paper's.
// Then the ideal-actuator bound, the baselines with the paper's PID loops, our best
// (tuned-law+ff-pi) and the baselines with the same feedforward loops.
const char* const kControllers[] = {
    "pid",     "improved-pid",    "improved-pid-filtered", "ideal",        "pure-pursuit",
    "stanley", "tuned-law+ff-pi", "pure-pursuit+ff-pi",    "stanley+ff-pi"};
// The robot starts off the path like the paper's Fig. 8: 0.1 m to the side, 5 degrees off.
constexpr double kStartLateral_m = 0.1;
constexpr double kStartHeading_deg = 5;
constexpr double kFig8Window_s = 15;
// The per-run CSVs keep every 5th control period (10 Hz) to stay small.
constexpr int kCsvEvery = 5;

int Fail(int code, std::string message) {
  return cli::Fail("experiment", code, std::move(message));
}

struct Aggregate {
  std::vector<double> tracked_length_m, run_time_s, rms_lateral_m, rms_lateral_turns_m,
      rms_lateral_straights_m, max_lateral_m, rms_heading_rad, saturation;
  int completed = 0;

  void Add(const RunMetrics& m) {
    tracked_length_m.push_back(m.tracked_length_m);
    run_time_s.push_back(m.run_time_s);
    rms_lateral_m.push_back(m.lateral.rms);
    rms_lateral_turns_m.push_back(m.lateral_turns.rms);
    rms_lateral_straights_m.push_back(m.lateral_straights.rms);
    max_lateral_m.push_back(m.lateral.max);
    rms_heading_rad.push_back(m.heading.rms);
    saturation.push_back(m.actuator_saturation_share);
    completed += m.outcome == RunOutcome::kReachedEnd;
  }
};

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

double Spread(const std::vector<double>& v) {  // sample standard deviation
  if (v.size() < 2) return 0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

std::string MeanSpread(const char* format, const std::vector<double>& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, Mean(v), Spread(v));
  return buf;
}

std::string Table(const std::map<std::string, Aggregate>& runs, double planned_m, int seeds,
                  PlantKind plant) {
  std::ostringstream out;
  out << "| controller | tracked length (m) | running time (min) | RMS lateral, straights (cm) "
         "| RMS lateral, turns (cm) | max lateral (cm) | actuator saturation | runs completed |\n"
         "|---|---|---|---|---|---|---|---|\n"
         "| paper: traditional PID | 1010 | 31 | - | - | - | - | - |\n"
         "| paper: improved PID | 990 | 27 | - | - | - | - | - |\n";
  for (const char* name : kControllers) {
    const Aggregate& a = runs.at(name);
    std::vector<double> minutes, straights_cm, turns_cm, max_cm;
    for (double t : a.run_time_s) minutes.push_back(t / 60);
    for (double e : a.rms_lateral_straights_m) straights_cm.push_back(100 * e);
    for (double e : a.rms_lateral_turns_m) turns_cm.push_back(100 * e);
    for (double e : a.max_lateral_m) max_cm.push_back(100 * e);
    out << "| " << name << " | " << MeanSpread("%.1f ± %.1f", a.tracked_length_m) << " | "
        << MeanSpread("%.1f ± %.1f", minutes) << " | " << MeanSpread("%.2f ± %.2f", straights_cm)
        << " | " << MeanSpread("%.2f ± %.2f", turns_cm) << " | "
        << MeanSpread("%.1f ± %.1f", max_cm) << " | " << std::lround(100 * Mean(a.saturation))
        << "% | " << a.completed << "/" << seeds << " |\n";
  }
  char planned[32];
  std::snprintf(planned, sizeof planned, "%.1f m", planned_m);
  out << "\nPlanned length " << planned << "; mean ± sample standard deviation over " << seeds
      << " sensor-noise seeds; " << PlantKindName(plant)
      << " plant with default actuators; a run that "
         "aborts (lateral error above 1 m) counts with its values up to the abort.\n";
  return out.str();
}

// ---- SVG -------------------------------------------------------------------------------------

const char* const kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd"};

struct Polyline {
  std::vector<Vec2> points;
  std::string colour;
  std::string label;
  bool dashed = false;
};

// Draws polylines into the box [x0, x0 + w] x [y0, y0 + h] (pixels) mapping `lo`..`hi`.
std::string PlotPolylines(const std::vector<Polyline>& lines, const Vec2& lo, const Vec2& hi,
                          double x0, double y0, double w, double h) {
  std::ostringstream out;
  const double sx = w / std::max(hi.x() - lo.x(), 1e-9);
  const double sy = h / std::max(hi.y() - lo.y(), 1e-9);
  out << "<rect x='" << x0 << "' y='" << y0 << "' width='" << w << "' height='" << h
      << "' fill='none' stroke='#999'/>\n";
  for (const Polyline& line : lines) {
    if (line.points.empty()) continue;
    out << "<polyline fill='none' stroke='" << line.colour << "' stroke-width='1.2'"
        << (line.dashed ? " stroke-dasharray='4 3'" : "") << " points='";
    char buf[64];
    for (const Vec2& p : line.points) {
      std::snprintf(buf, sizeof buf, "%.1f,%.1f ", x0 + (p.x() - lo.x()) * sx,
                    y0 + h - (p.y() - lo.y()) * sy);
      out << buf;
    }
    out << "'/>\n";
  }
  return out.str();
}

std::string Legend(const std::vector<Polyline>& lines, double x, double y) {
  std::ostringstream out;
  for (size_t i = 0; i < lines.size(); ++i) {
    const double ly = y + 16 * i;
    out << "<line x1='" << x << "' y1='" << ly << "' x2='" << x + 24 << "' y2='" << ly
        << "' stroke='" << lines[i].colour << "' stroke-width='2'"
        << (lines[i].dashed ? " stroke-dasharray='4 3'" : "") << "/><text x='" << x + 30 << "' y='"
        << ly + 4 << "' font-size='12'>" << lines[i].label << "</text>\n";
  }
  return out.str();
}

std::string AxisLabels(const Vec2& lo, const Vec2& hi, double x0, double y0, double w, double h,
                       const std::string& x_label, const std::string& y_label) {
  std::ostringstream out;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "<text x='%.0f' y='%.0f' font-size='11'>%.3g</text>"
                "<text x='%.0f' y='%.0f' font-size='11' text-anchor='end'>%.3g</text>"
                "<text x='%.0f' y='%.0f' font-size='11' text-anchor='end'>%.3g</text>"
                "<text x='%.0f' y='%.0f' font-size='11' text-anchor='end'>%.3g</text>\n",
                x0, y0 + h + 14, lo.x(), x0 + w, y0 + h + 14, hi.x(), x0 - 4, y0 + h, lo.y(),
                x0 - 4, y0 + 10, hi.y());
  out << buf << "<text x='" << x0 + w / 2 << "' y='" << y0 + h + 28
      << "' font-size='12' text-anchor='middle'>" << x_label << "</text><text x='" << x0 - 40
      << "' y='" << y0 + h / 2 << "' font-size='12' text-anchor='middle' transform='rotate(-90 "
      << x0 - 40 << " " << y0 + h / 2 << ")'>" << y_label << "</text>\n";
  return out.str();
}

// The cell spanning [0, 6] x [3, 9], the paper's cell (4); 0 if the plan has none.
int PaperCell4(const Mission& mission) {
  for (const Cell& cell : mission.cells) {
    Vec2 lo(1e18, 1e18), hi(-1e18, -1e18);
    for (const Vec2& p : cell.polygon.outer) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if ((lo - Vec2(0, 3)).norm() < 1e-6 && (hi - Vec2(6, 9)).norm() < 1e-6) return cell.number;
  }
  return 0;
}

struct NamedRun {
  std::string name;
  const SimulationResult* run;
};

std::string Fig7(const Mission& mission, int cell, const std::vector<NamedRun>& runs) {
  std::vector<Polyline> lines;
  Polyline planned{{}, "#000000", "planned path", true};
  for (const PathSample& s : mission.path) {
    if (mission.segments[s.segment].cell == cell) planned.points.push_back(s.position);
  }
  lines.push_back(planned);
  for (size_t i = 0; i < runs.size(); ++i) {
    Polyline line{{}, kColours[i % 4], runs[i].name, false};
    for (const SimSample& s : runs[i].run->samples) {
      if (mission.segments[s.segment].cell == cell) line.points.push_back(s.pose.position());
    }
    lines.push_back(line);
  }
  const Vec2 lo(-0.5, 2.7), hi(6.5, 9.3);
  const double scale = 110, x0 = 60, y0 = 40;
  const double w = (hi.x() - lo.x()) * scale, h = (hi.y() - lo.y()) * scale;
  std::ostringstream out;
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w + 340 << "' height='" << h + 90
      << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='" << x0
      << "' y='24' font-size='14'>Cell (4): planned path and tracked "
         "trajectories (seed 1), after the paper's Fig. 7</text>\n"
      << PlotPolylines(lines, lo, hi, x0, y0, w, h)
      << AxisLabels(lo, hi, x0, y0, w, h, "x (m)", "y (m)") << Legend(lines, x0 + w + 20, y0 + 10)
      << "</svg>\n";
  return out.str();
}

std::string Fig8(const std::vector<NamedRun>& runs) {
  std::vector<Polyline> lateral, heading;
  double lat_max = 0.05, head_max = 0.05;
  for (size_t i = 0; i < runs.size(); ++i) {
    Polyline l{{}, kColours[i % 4], runs[i].name, false}, th = l;
    for (const SimSample& s : runs[i].run->samples) {
      if (s.t_s > kFig8Window_s) break;
      l.points.emplace_back(s.t_s, s.lateral_error_m);
      th.points.emplace_back(s.t_s, s.heading_error_rad * 180 / M_PI);
      lat_max = std::max(lat_max, std::abs(s.lateral_error_m));
      head_max = std::max(head_max, std::abs(s.heading_error_rad * 180 / M_PI));
    }
    lateral.push_back(l);
    heading.push_back(th);
  }
  const double x0 = 70, w = 640, h = 220;
  const Vec2 lat_lo(0, -1.1 * lat_max), lat_hi(kFig8Window_s, 1.1 * lat_max);
  const Vec2 head_lo(0, -1.1 * head_max), head_hi(kFig8Window_s, 1.1 * head_max);
  std::ostringstream out;
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w + 340 << "' height='" << 2 * h + 140
      << "' font-family='sans-serif'>\n<rect width='100%' height='100%' "
      << "fill='white'/>\n<text x='" << x0 << "' y='24' font-size='14'>Displacement and "
      << "heading deviation over the first 15 s (seed 1), after the paper's Fig. 8</text>\n"
      << PlotPolylines(lateral, lat_lo, lat_hi, x0, 40, w, h)
      << AxisLabels(lat_lo, lat_hi, x0, 40, w, h, "", "lateral (m)")
      << PlotPolylines(heading, head_lo, head_hi, x0, 80 + h, w, h)
      << AxisLabels(head_lo, head_hi, x0, 80 + h, w, h, "time (s)", "heading (deg)")
      << Legend(lateral, x0 + w + 20, 50) << "</svg>\n";
  return out.str();
}

}  // namespace

int RunExperiment(const std::vector<std::string>& args) {
  CLI::App app{"Rerun the paper's tracking experiment in simulation.", "furrow experiment"};
  // The paper's field: relative to the working directory when run from a checkout, else the
  // copy in the source tree this binary was built from.
  std::string which, out_dir, field_path = "deploy/examples/paper-field.json";
  if (!std::filesystem::exists(field_path)) field_path = FURROW_PAPER_FIELD;
  std::string plant = "unicycle";
  int seeds = 5;
  bool print_json = false;
  app.add_option("EXPERIMENT", which, "which experiment: paper")->required();
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_option("--seeds", seeds, "number of sensor-noise seeds, 1..1000 (default 5)");
  app.add_option("--field", field_path, "the paper's field (default " + field_path + ")");
  app.add_option("--plant", plant, "unicycle | bicycle (default unicycle)");
  app.add_flag("--json", print_json, "print summary.json to stdout");
  if (std::optional<int> rc = ParseArgs(app, "experiment", args)) return *rc;
  if (which != "paper") return Fail(2, "unknown experiment '" + which + "' (expected paper)");
  if (seeds < 1 || seeds > 1000) return Fail(2, "--seeds: expected 1..1000");
  const StatusOr<PlantKind> plant_kind = ParsePlantKind(plant);
  if (!plant_kind.ok()) return Fail(2, "--plant: " + plant_kind.status().message());

  try {
    StatusOr<std::string> text = ReadTextFile(field_path);
    if (!text.ok()) return Fail(2, text.status().message());
    api::ApiResult<nlohmann::json> doc = api::ParseJson(*text);
    if (!doc.ok()) return Fail(2, field_path + ": " + doc.error().ToString());
    api::ApiResult<Field> field = api::FieldFromJson(*doc);
    if (!field.ok()) return Fail(2, field_path + ": " + field.error().ToString());
    StatusOr<Mission> mission = Plan(*field, PlanParams{});
    if (!mission.ok()) return Fail(1, "planner failed: " + mission.status().ToString());

    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(out_dir) / "runs", ec);
    if (ec) return Fail(2, "cannot create " + out_dir + ": " + ec.message());

    std::map<std::string, Aggregate> aggregates;
    std::map<std::string, SimulationResult> first_runs;  // seed 1, for the figures
    const int total = seeds * static_cast<int>(std::size(kControllers));
    int done = 0;
    for (const char* name : kControllers) {
      for (int seed = 1; seed <= seeds; ++seed) {
        std::cerr << "\rexperiment paper: run " << ++done << "/" << total << " (" << name
                  << ", seed " << seed << ")          " << std::flush;
        SimulationConfig config;
        config.controller = *ParseController(name);
        config.seed = static_cast<std::uint64_t>(seed);
        config.plant.kind = *plant_kind;
        config.start_offset = Pose2D{0, kStartLateral_m, kStartHeading_deg * M_PI / 180};
        StatusOr<SimulationResult> run = Simulate(*mission, config);
        if (!run.ok()) return Fail(1, "simulation failed: " + run.status().ToString());
        aggregates[name].Add(ComputeMetrics(*mission, *run));
        const std::string csv = (std::filesystem::path(out_dir) / "runs" /
                                 (std::string(name) + "-seed" + std::to_string(seed) + ".csv"))
                                    .string();
        if (Status s = WriteTextFile(csv, RunCsv(*mission, *run, kCsvEvery)); !s.ok()) {
          return Fail(2, s.message());
        }
        if (seed == 1) first_runs[name] = std::move(*run);
      }
    }
    std::cerr << "\n";

    const double planned_m = mission->path.back().s_m;
    nlohmann::json summary = {{"planned_length_m", planned_m},
                              {"seeds", seeds},
                              {"plant", PlantKindName(*plant_kind)},
                              {"controllers", nlohmann::json::object()}};
    for (const char* name : kControllers) {
      const Aggregate& a = aggregates[name];
      summary["controllers"][name] = {
          {"tracked_length_m", Mean(a.tracked_length_m)},
          {"run_time_s", Mean(a.run_time_s)},
          {"rms_lateral_m", Mean(a.rms_lateral_m)},
          {"rms_lateral_turns_m", Mean(a.rms_lateral_turns_m)},
          {"rms_lateral_straights_m", Mean(a.rms_lateral_straights_m)},
          {"max_lateral_m", Mean(a.max_lateral_m)},
          {"rms_heading_rad", Mean(a.rms_heading_rad)},
      };
    }
    const std::filesystem::path dir(out_dir);
    const std::string summary_text = summary.dump(2) + "\n";
    const int cell = PaperCell4(*mission);
    const std::vector<NamedRun> paper_runs = {
        {"traditional PID (pid)", &first_runs["pid"]},
        {"improved PID (improved-pid)", &first_runs["improved-pid"]},
        {"variant (improved-pid-filtered)", &first_runs["improved-pid-filtered"]}};
    std::vector<NamedRun> fig8_runs = paper_runs;
    fig8_runs.push_back({"ours (tuned-law+ff-pi)", &first_runs["tuned-law+ff-pi"]});
    const std::pair<std::filesystem::path, std::string> outputs[] = {
        {dir / "summary.json", summary_text},
        {dir / "table.md", Table(aggregates, planned_m, seeds, *plant_kind)},
        {dir / "fig7.svg", Fig7(*mission, cell, paper_runs)},
        {dir / "fig8.svg", Fig8(fig8_runs)},
    };
    for (const auto& [path, content] : outputs) {
      if (Status s = WriteTextFile(path.string(), content); !s.ok()) return Fail(2, s.message());
    }
    if (print_json) std::cout << summary_text;
    std::cout.flush();
    return 0;
  } catch (const std::exception& e) {
    return Fail(1, std::string("internal error: ") + e.what());
  }
}

}  // namespace furrow::cli
