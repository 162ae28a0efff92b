// The ros2 backend: drives any base that a ROS 2 driver serves, over plain Fast DDS (no ROS 2
// install), with ROS 2's topic names, type names and IDL layouts (dds/idl/ros2/ros2_msgs.idl,
// generated with -typeros2).
//
// Contract: CreateRos2Backend() makes its own participant with the fleet link's settings
// (DdsOptions: loopback by default, or an XML profile) and
//  - publishes geometry_msgs/msg/Twist (linear.x = v, angular.z = w) on `rt/cmd_vel`;
//  - subscribes nav_msgs/msg/Odometry on `rt/odom`: pose.pose.position x/y, yaw from the
//    orientation quaternion, twist.twist linear.x / angular.z as the measured velocities; the
//    odometry is also the "true" pose reported in telemetry;
//  both with ROS 2's default QoS: reliable, volatile, keep-last 10. Poses are stamped on
// arrival with the steady clock (now_s()), not with the message header (another clock). The
// listener thread stores the newest pose under a lock; the other calls are the control
// loop's. Advance() does nothing (time passes by itself) and BeginMission() leaves the robot
// where it is. The destructor publishes a zero Twist before leaving the domain.
#pragma once

#include <memory>

#include "backend.h"
#include "dds/participant.h"
#include "engine/status.h"

namespace furrow::agent {

inline constexpr char kRos2CmdVelTopic[] = "rt/cmd_vel";
inline constexpr char kRos2OdomTopic[] = "rt/odom";

StatusOr<std::unique_ptr<RobotBackend>> CreateRos2Backend(const fleet::DdsOptions& dds);

// Yaw (rotation about z) of a unit quaternion, in (-pi, pi].
double YawFromQuaternion(double x, double y, double z, double w);

}  // namespace furrow::agent
