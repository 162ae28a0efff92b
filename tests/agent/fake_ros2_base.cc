// fake-ros2-base: a stand-in for a ROS 2 base driver, for the ros2 backend's tests. Subscribes
// geometry_msgs/msg/Twist on rt/cmd_vel, integrates an ideal unicycle under the latest command
// (zero when none came for --cmd-timeout-s, as base drivers do), and publishes
// nav_msgs/msg/Odometry on rt/odom at --rate-hz, with ROS 2's type names and default QoS, on
// the fleet's participant settings (--dds-profile, loopback by default; --domain). Logs JSON
// lines on stderr: "ready" once publishing, "stopped" with the final pose on SIGTERM/SIGINT
// (exit 0).
#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "dds/participant.h"
#include "ros2_backend.h"
#include "ros2_msgsPubSubTypes.h"
#include "ros2_qos.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void OnSignal(int) {
  g_stop.store(true);
}

class CmdVelListener : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    geometry_msgs::msg::Twist twist;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&twist, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mu_);
      v_mps_ = twist.linear().x();
      w_radps_ = twist.angular().z();
      at_ = Clock::now();
      ++count_;
    }
  }
  // The command to apply now: zero once it is older than `timeout_s`.
  void Latest(double timeout_s, double* v, double* w, long* count) {
    std::lock_guard<std::mutex> lock(mu_);
    const bool fresh = std::chrono::duration<double>(Clock::now() - at_).count() <= timeout_s;
    *v = fresh ? v_mps_ : 0;
    *w = fresh ? w_radps_ : 0;
    *count = count_;
  }

 private:
  std::mutex mu_;
  double v_mps_ = 0, w_radps_ = 0;
  Clock::time_point at_{};
  long count_ = 0;
};

void Log(const nlohmann::json& line) {
  std::fprintf(stderr, "%s\n", line.dump().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  furrow::fleet::DdsOptions dds;
  dds.participant_name = "fake-ros2-base";
  double x = 0, y = 0, theta = 0, rate_hz = 50, cmd_timeout_s = 0.5;
  CLI::App app{"A fake ROS 2 base: rt/cmd_vel (Twist) in, rt/odom (Odometry) out.",
               "fake-ros2-base"};
  app.add_option("--domain", dds.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 232));
  app.add_option("--dds-profile", dds.profile, "loopback (default) or a Fast DDS XML file");
  app.add_option("--x", x, "start x, m");
  app.add_option("--y", y, "start y, m");
  app.add_option("--theta", theta, "start heading, rad");
  app.add_option("--rate-hz", rate_hz, "odometry rate (default 50)")->check(CLI::Range(1, 1000));
  app.add_option("--cmd-timeout-s", cmd_timeout_s, "stop without cmd_vel this long (default 0.5)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  furrow::StatusOr<fdds::DomainParticipant*> created = furrow::fleet::CreateParticipant(dds);
  if (!created.ok()) {
    Log({{"event", "error"}, {"msg", created.status().message()}});
    return 1;
  }
  fdds::DomainParticipant* participant = *created;
  fdds::TypeSupport twist_type(new geometry_msgs::msg::TwistPubSubType());
  fdds::TypeSupport odom_type(new nav_msgs::msg::OdometryPubSubType());
  twist_type.register_type(participant);
  odom_type.register_type(participant);
  fdds::Topic* cmd_topic = participant->create_topic(
      furrow::agent::kRos2CmdVelTopic, twist_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* odom_topic = participant->create_topic(
      furrow::agent::kRos2OdomTopic, odom_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  CmdVelListener listener;
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataReader* reader =
      subscriber == nullptr || cmd_topic == nullptr
          ? nullptr
          : subscriber->create_datareader(cmd_topic, furrow::agent::Ros2ReaderQos(), &listener);
  fdds::DataWriter* writer =
      publisher == nullptr || odom_topic == nullptr
          ? nullptr
          : publisher->create_datawriter(odom_topic, furrow::agent::Ros2WriterQos());
  if (reader == nullptr || writer == nullptr) {
    Log({{"event", "error"}, {"msg", "cannot create the ROS 2 reader and writer"}});
    furrow::fleet::DestroyParticipant(participant);
    return 1;
  }

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  Log({{"event", "ready"}, {"domain", dds.domain}});

  const double period_s = 1.0 / rate_hz;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
  const auto start = Clock::now();
  auto next = start;
  double odometer_m = 0;
  long commands = 0;
  nav_msgs::msg::Odometry odom;
  odom.header().frame_id("odom");
  odom.child_frame_id("base_link");
  while (!g_stop.load()) {
    double v = 0, w = 0;
    listener.Latest(cmd_timeout_s, &v, &w, &commands);
    // Exact unicycle integration over the period (an arc, or a line when w is ~0).
    if (std::abs(w) > 1e-9) {
      x += v / w * (std::sin(theta + w * period_s) - std::sin(theta));
      y -= v / w * (std::cos(theta + w * period_s) - std::cos(theta));
    } else {
      x += v * period_s * std::cos(theta);
      y += v * period_s * std::sin(theta);
    }
    theta = std::remainder(theta + w * period_s, 2 * M_PI);
    odometer_m += std::abs(v) * period_s;

    const double t_s = std::chrono::duration<double>(Clock::now() - start).count();
    odom.header().stamp().sec(static_cast<int32_t>(t_s));
    odom.header().stamp().nanosec(static_cast<uint32_t>((t_s - std::floor(t_s)) * 1e9));
    odom.pose().pose().position().x(x);
    odom.pose().pose().position().y(y);
    odom.pose().pose().orientation().z(std::sin(theta / 2));
    odom.pose().pose().orientation().w(std::cos(theta / 2));
    odom.twist().twist().linear().x(v);
    odom.twist().twist().angular().z(w);
    writer->write(&odom);
    next += period;
    std::this_thread::sleep_until(next);
  }
  Log({{"event", "stopped"},
       {"x", x},
       {"y", y},
       {"theta", theta},
       {"odometer_m", odometer_m},
       {"cmd_vel_received", commands}});
  furrow::fleet::DestroyParticipant(participant);
  return 0;
}
