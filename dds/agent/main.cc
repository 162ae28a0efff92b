// furrow-agent: the robot's end of the fleet. Receives missions over DDS, tracks them with the
// engine's controller against a backend (the simulated robot or a ROS 2 base), streams
// telemetry and reports state. Flags are documented by --help; exit 2 on bad flags, 1 when
// the link or the backend cannot start, 0 after SIGTERM/SIGINT (zero velocity and a final
// state first). Logs are JSON lines on stderr.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "agent.h"
#include "dds/robot_link.h"
#include "engine/plant.h"
#include "engine/simulation.h"
#include "ros2_backend.h"
#include "sim_backend.h"

namespace {

using furrow::Status;
using furrow::StatusOr;
using namespace furrow::agent;

std::atomic<bool> g_stop{false};

void OnSignal(int) {
  g_stop.store(true);
}

double WallNow_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void LogLine(const std::string& robot_id, const std::string& event, const std::string& message) {
  const nlohmann::json line = {{"event", event}, {"robot_id", robot_id}, {"msg", message}};
  std::fprintf(stderr, "%s\n", line.dump().c_str());
}

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "furrow-agent: %s\n", message.c_str());
  return code;
}

struct Flags {
  std::string robot_id;
  std::string backend = "sim";
  std::string controller = furrow::kDefaultControllerName;
  std::string plant;  // empty: each mission robot's (PlantForRobot)
  double rate_hz = 50;
  double time_scale = 1;
  std::string dds_profile = "loopback";
  std::string dds_security;
  int domain = 0;
  double telemetry_hz = 10;
  double pose_timeout_s = 1;
  double link_timeout_s = 5;
  std::string on_link_loss = "continue";
  std::uint64_t seed = 1;
  double lease_s = 2;
  std::string state_dir;
};

// The progress file in --state-dir, else in systemd's StateDirectory= ($STATE_DIRECTORY, the
// first of a colon-separated list); "" = none.
std::string ProgressPath(const Flags& f) {
  std::string dir = f.state_dir;
  if (dir.empty()) {
    const char* from_systemd = std::getenv("STATE_DIRECTORY");
    dir = from_systemd ? std::string(from_systemd).substr(0, std::string(from_systemd).find(':'))
                       : "";
  }
  return dir.empty() ? "" : dir + "/progress-" + f.robot_id + ".json";
}

}  // namespace

int main(int argc, char** argv) {
  Flags f;
  CLI::App app{
      "furrow-agent: receives Furrow missions over DDS, tracks them with the engine's "
      "controller and streams telemetry back to furrowd.",
      "furrow-agent"};
  app.add_option("--robot-id", f.robot_id,
                 "this robot's id (letters, digits, '-', '_', '.'; 1 to 64 characters)")
      ->required();
  app.add_option("--backend", f.backend,
                 "sim (the engine's simulated robot) | ros2 (geometry_msgs/Twist on rt/cmd_vel, "
                 "nav_msgs/Odometry from rt/odom) (default sim)")
      ->check(CLI::IsMember({"sim", "ros2"}));
  app.add_option("--controller", f.controller,
                 "as `furrow simulate`: pid | improved-pid | improved-pid-filtered | ideal | "
                 "ff-pi | pure-pursuit | stanley | tuned-law | PATH+LOOP, e.g. tuned-law+ff-pi "
                 "(default " +
                     f.controller +
                     ", the best in the experiment); with ros2 only the path controller applies, "
                     "the base runs its own velocity loops");
  app.add_option("--rate-hz", f.rate_hz,
                 "control rate in periods per second of robot time "
                 "(default 50)")
      ->check(CLI::Range(1.0, 1000.0));
  app.add_option("--time-scale", f.time_scale,
                 "sim only: simulated seconds per wall second (default 1); the control law still "
                 "runs every simulated period")
      ->check(CLI::Range(0.01, 1e6));
  app.add_option("--dds-profile", f.dds_profile,
                 "loopback (127.0.0.1 only, the default) or a Fast DDS XML profiles file");
  app.add_option("--dds-security", f.dds_security,
                 "DDS Security folder of deploy/dds-security/make-certs.sh: authenticate as "
                 "robot.<robot id>, encrypt, and obey the signed permissions (default off)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--domain", f.domain, "DDS domain id, 0..232 (default 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--telemetry-hz", f.telemetry_hz,
                 "telemetry samples per second of mission time (default 10, at most --rate-hz)")
      ->check(CLI::Range(0.01, 1000.0));
  app.add_option("--pose-timeout-s", f.pose_timeout_s,
                 "hold (zero velocity) when the pose is older than this (default 1)")
      ->check(CLI::Range(0.001, 3600.0));
  app.add_option("--link-timeout-s", f.link_timeout_s,
                 "the link to furrowd counts as lost after this long (default 5)")
      ->check(CLI::Range(0.001, 86400.0));
  app.add_option("--on-link-loss", f.on_link_loss,
                 "continue (keep tracking, telemetry kept for furrowd) | stop (zero velocity "
                 "until the link returns) (default continue)")
      ->check(CLI::IsMember({"continue", "stop"}));
  app.add_option("--seed", f.seed, "sim only: sensor noise seed, as `furrow simulate` (default 1)");
  app.add_option("--plant", f.plant,
                 "unicycle | bicycle (default: the mission robot's, bicycle for kinematics car, "
                 "unicycle for differential): the simulated plant, and how a stop is turned: on "
                 "the spot (unicycle) or forward on the tightest arc");
  app.add_option("--liveliness-lease-s", f.lease_s,
                 "furrowd sees this robot offline this long after the agent stops (default 2)")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--state-dir", f.state_dir,
                 "folder for the progress file (progress-<robot id>.json) that lets a restarted "
                 "agent resume the mission it was driving (default $STATE_DIRECTORY as systemd's "
                 "StateDirectory= sets it, else no progress file)")
      ->check(CLI::ExistingDirectory);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  AgentConfig config;
  config.robot_id = f.robot_id;
  StatusOr<furrow::ControllerSpec> spec = furrow::ParseController(f.controller);
  if (!spec.ok()) return Fail(2, "--controller: " + spec.status().message());
  config.control.controller = *spec;
  if (!f.plant.empty()) {
    StatusOr<furrow::PlantKind> plant = furrow::ParsePlantKind(f.plant);
    if (!plant.ok()) return Fail(2, "--plant: " + plant.status().message());
    config.fixed_plant = *plant;
  }
  config.control.period_s = 1.0 / f.rate_hz;
  config.control.seed = f.seed;
  if (f.telemetry_hz > f.rate_hz) return Fail(2, "--telemetry-hz must not exceed --rate-hz");
  config.telemetry_hz = f.telemetry_hz;
  config.pose_timeout_s = f.pose_timeout_s;
  config.link_timeout_s = f.link_timeout_s;
  config.on_link_loss =
      f.on_link_loss == "stop" ? LinkLossPolicy::kStop : LinkLossPolicy::kContinue;
  config.progress_path = ProgressPath(f);
  config.log = [id = f.robot_id](const std::string& event, const std::string& message) {
    LogLine(id, event, message);
  };

  furrow::fleet::DdsOptions dds;
  dds.profile = f.dds_profile;
  dds.domain = f.domain;
  dds.participant_name = "agent-" + f.robot_id;
  dds.liveliness_lease_s = f.lease_s;
  dds.security_dir = f.dds_security;

  std::unique_ptr<RobotBackend> backend;
  if (f.backend == "sim") {
    StatusOr<std::unique_ptr<SimBackend>> sim =
        SimBackend::Create(config.control, config.fixed_plant);
    if (!sim.ok()) return Fail(2, sim.status().message());
    backend = std::move(*sim);
  } else {
    if (f.time_scale != 1) return Fail(2, "--time-scale: the ros2 backend runs in wall time");
    furrow::fleet::DdsOptions ros2 = dds;
    ros2.participant_name = "agent-" + f.robot_id + "-ros2";
    // The base's driver is no member of the fleet's PKI: its topics stay unsecured.
    ros2.security_dir.clear();
    StatusOr<std::unique_ptr<RobotBackend>> created = CreateRos2Backend(ros2);
    if (!created.ok()) {
      const bool bad = created.status().code() == furrow::StatusCode::kInvalidArgument;
      return Fail(bad ? 2 : 1, "ros2 backend: " + created.status().message());
    }
    backend = std::move(*created);
  }

  Agent agent(config, *backend, nullptr);
  furrow::fleet::RobotLinkOptions link_options;
  link_options.robot_id = f.robot_id;
  link_options.dds = dds;
  furrow::fleet::RobotLinkCallbacks callbacks;
  callbacks.on_mission = [&agent](const furrow::fleet::MissionOrder& o) { agent.OnMission(o); };
  callbacks.on_command = [&agent](const furrow::fleet::Command& c) { agent.OnCommand(c); };
  StatusOr<std::unique_ptr<furrow::fleet::RobotLink>> link =
      furrow::fleet::RobotLink::Create(link_options, callbacks);
  if (!link.ok()) {
    const bool bad = link.status().code() == furrow::StatusCode::kInvalidArgument;
    return Fail(bad ? 2 : 1, "fleet link: " + link.status().message());
  }
  agent.AttachLink(link->get());

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);

  char ready[200];
  std::snprintf(ready, sizeof ready,
                "backend %s, controller %s, %.0f Hz, time scale %g, domain %d, DDS security %s",
                f.backend.c_str(), furrow::ControllerName(*spec).c_str(), f.rate_hz, f.time_scale,
                f.domain, f.dds_security.empty() ? "off" : "on");
  LogLine(f.robot_id, "ready", ready);

  // One control period per tick; the wall clock paces it at period / time scale.
  using Clock = std::chrono::steady_clock;
  const auto wall_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config.control.period_s / f.time_scale));
  auto next = Clock::now();
  while (!g_stop.load()) {
    agent.Tick(WallNow_s());
    next += wall_period;
    const auto now = Clock::now();
    // After a stall (a suspended process) resume the pace instead of bursting to catch up.
    if (now - next > std::chrono::milliseconds(500)) next = now;
    std::this_thread::sleep_until(next);
  }
  agent.Shutdown(WallNow_s());
  LogLine(f.robot_id, "stopped", furrow::fleet::RobotModeName(agent.state().mode));
  return 0;
}
