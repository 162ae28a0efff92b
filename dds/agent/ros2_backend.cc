// One of the two agent translation units that include Fast DDS (with main.cc's link).
#include "ros2_backend.h"

#include <chrono>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <mutex>
#include <optional>
#include <utility>

#include "dds/participant.h"  // the fleet link's factory: the same transports
#include "ros2_msgsPubSubTypes.h"
#include "ros2_qos.h"

namespace furrow::agent {

namespace fdds = eprosima::fastdds::dds;

double YawFromQuaternion(double x, double y, double z, double w) {
  return std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

namespace {

double SteadyNow_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class Ros2Backend : public RobotBackend, public fdds::DataReaderListener {
 public:
  ~Ros2Backend() override {
    if (cmd_writer_ != nullptr) {
      SendVelocity({});
      // Give the base the zero before the writer goes away (matched readers only).
      cmd_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1.0));
    }
    fleet::DestroyParticipant(participant_);
  }

  Status Init(const fleet::DdsOptions& dds) {
    StatusOr<fdds::DomainParticipant*> participant = fleet::CreateParticipant(dds);
    if (!participant.ok()) return participant.status();
    participant_ = *participant;
    fdds::TypeSupport twist(new geometry_msgs::msg::TwistPubSubType());
    fdds::TypeSupport odom(new nav_msgs::msg::OdometryPubSubType());
    if (twist.register_type(participant_) != ReturnCode_t::RETCODE_OK ||
        odom.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      return Status::Internal("cannot register the ROS 2 types");
    }
    fdds::Topic* cmd_topic = participant_->create_topic(kRos2CmdVelTopic, twist.get_type_name(),
                                                        fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* odom_topic =
        participant_->create_topic(kRos2OdomTopic, odom.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Publisher* publisher = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::Subscriber* subscriber = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (cmd_topic == nullptr || odom_topic == nullptr || publisher == nullptr ||
        subscriber == nullptr) {
      return Status::Internal("cannot create the ROS 2 topics");
    }
    cmd_writer_ = publisher->create_datawriter(cmd_topic, Ros2WriterQos());
    odom_reader_ = subscriber->create_datareader(odom_topic, Ros2ReaderQos(), this);
    if (cmd_writer_ == nullptr || odom_reader_ == nullptr) {
      return Status::Internal("cannot create the ROS 2 writer and reader");
    }
    return Status::Ok();
  }

  Status BeginMission(const Mission&, double) override { return Status::Ok(); }

  void SendVelocity(const VelocityCommand& command) override {
    geometry_msgs::msg::Twist twist;
    twist.linear().x(command.speed_mps);
    twist.angular().z(command.angular_speed_radps);
    cmd_writer_->write(&twist);
  }

  void Stop() override { SendVelocity({}); }

  void Advance() override {}

  std::optional<PoseReading> LatestPose() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return latest_;
  }

  double now_s() const override { return SteadyNow_s(); }
  bool simulated() const override { return false; }

  void on_data_available(fdds::DataReader* reader) override {
    nav_msgs::msg::Odometry odom;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&odom, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto& p = odom.pose().pose();
      const auto& q = p.orientation();
      PoseReading reading;
      reading.true_pose = {p.position().x(), p.position().y(),
                           YawFromQuaternion(q.x(), q.y(), q.z(), q.w())};
      reading.true_speed_mps = odom.twist().twist().linear().x();
      reading.measured.pose = reading.true_pose;
      reading.measured.speed_mps = reading.true_speed_mps;
      reading.measured.angular_speed_radps = odom.twist().twist().angular().z();
      reading.stamp_s = SteadyNow_s();
      std::lock_guard<std::mutex> lock(mu_);
      latest_ = reading;
    }
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* cmd_writer_ = nullptr;
  fdds::DataReader* odom_reader_ = nullptr;
  mutable std::mutex mu_;
  std::optional<PoseReading> latest_;  // guarded by mu_
};

}  // namespace

StatusOr<std::unique_ptr<RobotBackend>> CreateRos2Backend(const fleet::DdsOptions& dds) {
  auto backend = std::make_unique<Ros2Backend>();
  if (Status s = backend->Init(dds); !s.ok()) return s;
  return std::unique_ptr<RobotBackend>(std::move(backend));
}

}  // namespace furrow::agent
