// Test helpers for the fleet tests: a scripted robot on a real RobotLink (loopback DDS, this test
// process's own domain) that records what furrowd sends it and publishes what the test says, and
// a small planned mission document.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "api/codec.h"
#include "dds/robot_link.h"
#include "engine/planner.h"
#include "support/dds_domain.h"

namespace furrow::testing {

inline fleet::DdsOptions TestDds(const std::string& name) {
  fleet::DdsOptions options;
  options.domain = TestDdsDomain();
  options.participant_name = name;
  options.liveliness_lease_s = 1;
  return options;
}

// The field JSON of the agent runs: 6 m x 3 m, about 60 m of path, 100 s of mission time, a
// few seconds at 40x.
// The events of an SSE body, as (event, data JSON).
inline std::vector<std::pair<std::string, nlohmann::json>> ParseEvents(const std::string& bytes) {
  std::vector<std::pair<std::string, nlohmann::json>> events;
  std::size_t at = bytes.find("\r\n\r\n");
  if (at == std::string::npos) return events;
  at += 4;
  while (at < bytes.size()) {
    const std::size_t end = bytes.find("\n\n", at);
    if (end == std::string::npos) break;
    const std::string frame = bytes.substr(at, end - at);
    at = end + 2;
    std::string event, data;
    std::size_t line_start = 0;
    while (line_start <= frame.size()) {
      std::size_t line_end = frame.find('\n', line_start);
      if (line_end == std::string::npos) line_end = frame.size();
      const std::string line = frame.substr(line_start, line_end - line_start);
      if (line.rfind("event: ", 0) == 0) event = line.substr(7);
      if (line.rfind("data: ", 0) == 0) data = line.substr(6);
      line_start = line_end + 1;
    }
    if (!event.empty()) events.emplace_back(event, nlohmann::json::parse(data, nullptr, false));
  }
  return events;
}

inline constexpr char kSmallField[] = R"({"name":"plot","boundary":[[0,0],[6,0],[6,3],[0,3]]})";

// The mission document of a 12 m x 6 m rectangle, as furrowd stores it.
inline std::string SmallMissionDocument() {
  Field field;
  field.name = "small";
  field.boundary = {{0, 0}, {12, 0}, {12, 6}, {0, 6}};
  PlanParams params;
  params.swath_width_m = 1.0;
  params.order = CellOrderMethod::kPaper;
  params.measure_coverage = false;
  StatusOr<Mission> mission = Plan(field, params);
  EXPECT_TRUE(mission.ok()) << mission.status().ToString();
  if (!mission.ok()) return "{}";
  api::MissionJsonOptions options;
  options.field = &field;
  return api::MissionToJson(*mission, options).dump();
}

class ScriptedRobot {
 public:
  explicit ScriptedRobot(const std::string& id) : id_(id) {
    fleet::RobotLinkOptions options;
    options.robot_id = id;
    options.dds = TestDds("robot-" + id);
    fleet::RobotLinkCallbacks callbacks;
    callbacks.on_mission = [this](const fleet::MissionOrder& order) {
      std::lock_guard<std::mutex> lock(mu_);
      orders_.push_back(order);
    };
    callbacks.on_command = [this](const fleet::Command& command) {
      std::lock_guard<std::mutex> lock(mu_);
      commands_.push_back(command);
    };
    auto link = fleet::RobotLink::Create(options, callbacks);
    EXPECT_TRUE(link.ok()) << link.status().ToString();
    if (link.ok()) link_ = std::move(link).value();
    state_.robot_id = id;
  }

  const std::string& id() const { return id_; }
  fleet::RobotLink& link() { return *link_; }
  fleet::RobotState& state() { return state_; }

  // Publishes state() after `change` was applied to it.
  template <typename Change>
  void Report(Change change) {
    change(state_);
    Status s = link_->PublishState(state_);
    EXPECT_TRUE(s.ok()) << s.ToString();
  }
  void Report() {
    Report([](fleet::RobotState&) {});
  }

  // Echoes `order` with `mode`.
  void Work(const fleet::MissionOrder& order, fleet::RobotMode mode, double progress = 0) {
    Report([&](fleet::RobotState& s) {
      s.mission_id = order.mission_id;
      s.run_id = order.run_id;
      s.dispatch_id = order.dispatch_id;
      s.mode = mode;
      s.progress = progress;
    });
  }

  std::size_t order_count() {
    std::lock_guard<std::mutex> lock(mu_);
    return orders_.size();
  }
  std::optional<fleet::MissionOrder> WaitForOrder(std::size_t count = 1, double timeout_s = 10) {
    if (!WaitUntil([&] { return order_count() >= count; }, timeout_s)) return std::nullopt;
    std::lock_guard<std::mutex> lock(mu_);
    return orders_[count - 1];
  }
  std::optional<fleet::Command> WaitForCommand(double timeout_s = 10) {
    auto count = [&] {
      std::lock_guard<std::mutex> lock(mu_);
      return commands_.size();
    };
    if (!WaitUntil([&] { return count() >= 1; }, timeout_s)) return std::nullopt;
    std::lock_guard<std::mutex> lock(mu_);
    return commands_.back();
  }
  std::size_t CommandCount(fleet::CommandKind kind) {
    std::lock_guard<std::mutex> lock(mu_);
    std::size_t n = 0;
    for (const fleet::Command& c : commands_) n += c.kind == kind;
    return n;
  }
  // The nth (from 1) command of `kind` received (re-sends counted), once it is.
  std::optional<fleet::Command> WaitForCommandOf(fleet::CommandKind kind, std::size_t nth = 1,
                                                 double timeout_s = 10) {
    std::optional<fleet::Command> found;
    WaitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(mu_);
          std::size_t seen = 0;
          for (const fleet::Command& c : commands_) {
            if (c.kind == kind && ++seen == nth) found = c;
          }
          return found.has_value();
        },
        timeout_s);
    return found;
  }

 private:
  const std::string id_;
  fleet::RobotState state_;
  std::mutex mu_;
  std::vector<fleet::MissionOrder> orders_;
  std::vector<fleet::Command> commands_;
  // Last, so it is destroyed first: its DDS threads call the callbacks that fill the above.
  std::unique_ptr<fleet::RobotLink> link_;
};

}  // namespace furrow::testing
