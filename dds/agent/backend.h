// RobotBackend: what furrow-agent drives — the simulated robot or a real base over ROS 2.
//
// Contract: the control loop calls, once per control period and in this order, LatestPose(),
// SendVelocity() and Advance(). SendVelocity() sets the desired body velocity for the coming
// period; the backend's own velocity control (the engine's inner loops for `sim`, the base
// driver for `ros2`) turns it into actuator signals. Advance() moves simulated time by one
// period (a real base ignores it: its time passes by itself). Poses carry a timestamp on the
// backend's clock (now_s()), so the agent can tell a pose that stopped updating. Not thread-safe
// except where a backend says so; only the control loop's thread calls it.
#pragma once

#include <optional>

#include "engine/control.h"
#include "engine/mission.h"
#include "engine/status.h"

namespace furrow::agent {

struct PoseReading {
  Measurement measured;  // what the controller sees (noisy in the simulator)
  Pose2D true_pose;      // what telemetry reports: the plant's truth, or the base's odometry
  double true_speed_mps = 0;
  double stamp_s = 0;  // on the backend's clock
};

class RobotBackend {
 public:
  virtual ~RobotBackend() = default;
  // A mission is about to start at arc length start_s_m of its path (0, or where a resumed run
  // goes on): the simulator puts its robot at rest on that point (so a run from the start equals
  // `furrow simulate` with the same seed); a real base stays where it is.
  virtual Status BeginMission(const Mission& mission, double start_s_m) = 0;
  virtual void SendVelocity(const VelocityCommand& command) = 0;
  // Stands still with no mission: zero velocity, and the simulator's actuators at rest rather
  // than its inner loops chasing sensor noise around zero (they restart bumplessly on the next
  // SendVelocity()). Replaces SendVelocity() for that period.
  virtual void Stop() = 0;
  virtual void Advance() = 0;
  // The newest pose, or nothing before the first one.
  virtual std::optional<PoseReading> LatestPose() const = 0;
  virtual double now_s() const = 0;
  // True when time is simulated (Advance() moves it): only then may the loop run faster than
  // wall time.
  virtual bool simulated() const = 0;
};

}  // namespace furrow::agent
