// RobotLink: the robot's participant in partition "robot.<id>", its unacknowledged telemetry
// and the thread that re-sends it.
#include "dds/robot_link.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <mutex>
#include <thread>

#include "dds_common.h"

namespace furrow::fleet {
namespace {

namespace fdds = internal::fdds;
using Clock = std::chrono::steady_clock;

// Samples per re-sent batch, and batches written before waiting for the readers'
// acknowledgements: a burst stays well inside the writer's keep-last history, so re-sent
// batches are not overwritten before they are delivered.
constexpr std::size_t kResendBatchSamples = 500;
constexpr int kResendBurstBatches = internal::kTelemetryHistoryBatches / 4;
constexpr double kResendAckWaitS = 0.5;

struct KeptSample {
  int64_t mission_id;
  int64_t run_id;
  TelemetrySample sample;
  Clock::time_point sent;
};

class RobotLinkImpl final : public RobotLink, private fdds::DataWriterListener {
 public:
  RobotLinkImpl(const RobotLinkOptions& options, RobotLinkCallbacks callbacks)
      : options_(options),
        mission_listener_([this, on_mission = std::move(callbacks.on_mission)](
                              const MissionOrder& order, const fdds::SampleInfo&) {
          if (order.robot_id == options_.robot_id && on_mission) on_mission(order);
        }),
        command_listener_([this, on_command = std::move(callbacks.on_command)](
                              const Command& command, const fdds::SampleInfo&) {
          if (command.robot_id == options_.robot_id && on_command) on_command(command);
        }),
        ack_listener_([this](const TelemetryAck& ack, const fdds::SampleInfo&) {
          if (ack.robot_id == options_.robot_id) Trim(ack);
        }),
        link_lost_at_(Clock::now()) {
    if (options_.dds.participant_name.empty()) {
      options_.dds.participant_name = "agent-" + options_.robot_id;
    }
    if (options_.dds.security_identity.empty()) {
      options_.dds.security_identity = internal::RobotPartition(options_.robot_id);
    }
  }

  ~RobotLinkImpl() override {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    if (resender_.joinable()) resender_.join();
    internal::DestroyParticipant(participant_);
  }

  Status Init() {
    Status st = internal::ValidateRobotId(options_.robot_id);
    if (!st.ok()) return st;
    if (options_.max_unacked_samples == 0 || !(options_.resend_after_s > 0)) {
      return Status::InvalidArgument("max_unacked_samples and resend_after_s must be positive");
    }
    StatusOr<fdds::DomainParticipant*> participant = internal::CreateParticipant(options_.dds);
    if (!participant.ok()) return participant.status();
    participant_ = *participant;
    fdds::Topic* topics[5] = {};
    const char* names[5] = {internal::kMissionTopic, internal::kCommandTopic, internal::kAckTopic,
                            internal::kStateTopic, internal::kTelemetryTopic};
    for (int i = 0; i < 5; ++i) {
      StatusOr<fdds::Topic*> topic = internal::CreateTopic(participant_, names[i]);
      if (!topic.ok()) return topic.status();
      topics[i] = *topic;
    }
    const std::string partition = internal::RobotPartition(options_.robot_id);
    fdds::PublisherQos pub_qos;
    pub_qos.partition().push_back(partition.c_str());
    fdds::SubscriberQos sub_qos;
    sub_qos.partition().push_back(partition.c_str());
    fdds::Publisher* publisher = participant_->create_publisher(pub_qos);
    fdds::Subscriber* subscriber = participant_->create_subscriber(sub_qos);
    if (publisher == nullptr || subscriber == nullptr) {
      return Status::Internal("cannot create DDS publisher and subscriber");
    }
    if (subscriber->create_datareader(topics[0], internal::OrderReaderQos(), &mission_listener_) ==
            nullptr ||
        subscriber->create_datareader(topics[1], internal::OrderReaderQos(), &command_listener_) ==
            nullptr ||
        subscriber->create_datareader(topics[2], internal::OrderReaderQos(), &ack_listener_) ==
            nullptr) {
      return Status::Internal("cannot create DDS readers for missions, commands and acks");
    }
    state_writer_ = publisher->create_datawriter(
        topics[3], internal::StateWriterQos(options_.dds.liveliness_lease_s));
    telemetry_writer_ =
        publisher->create_datawriter(topics[4], internal::TelemetryWriterQos(), this);
    if (state_writer_ == nullptr || telemetry_writer_ == nullptr) {
      return Status::Internal("cannot create DDS writers for robot state and telemetry");
    }
    // A match seen while the writer was being created left resend_all_ set for this thread.
    resender_ = std::thread([this] { ResendLoop(); });
    return Status::Ok();
  }

  Status PublishState(const RobotState& state) override {
    msg::RobotState msg = ToMsg(state);
    msg.robot_id(options_.robot_id);
    if (!state_writer_->write(&msg)) return Status::Internal("DDS write of robot state failed");
    return Status::Ok();
  }

  Status SendTelemetry(int64_t mission_id, int64_t run_id,
                       std::vector<TelemetrySample> samples) override {
    if (samples.empty()) return Status::Ok();
    TelemetryBatch batch{options_.robot_id, mission_id, run_id, std::move(samples)};
    {
      std::lock_guard lock(mu_);
      const Clock::time_point now = Clock::now();
      for (const TelemetrySample& s : batch.samples) kept_.push_back({mission_id, run_id, s, now});
      while (kept_.size() > options_.max_unacked_samples) {
        kept_.pop_front();
        ++dropped_;
      }
    }
    return Write(batch);
  }

  bool link_up() const override {
    std::lock_guard lock(mu_);
    return link_up_;
  }

  double seconds_since_link_up() const override {
    std::lock_guard lock(mu_);
    if (link_up_) return 0;
    return std::chrono::duration<double>(Clock::now() - link_lost_at_).count();
  }

  std::size_t unacked_samples() const override {
    std::lock_guard lock(mu_);
    return kept_.size();
  }

  int64_t dropped_samples() const override {
    std::lock_guard lock(mu_);
    return dropped_;
  }

 private:
  Status Write(const TelemetryBatch& batch) {
    msg::TelemetryBatch msg = ToMsg(batch);
    // SendTelemetry and the resender write from two threads; Fast DDS 2.9 computes the key
    // (into the type support's one shared key buffer) before it takes the writer's lock.
    std::lock_guard write_lock(write_mu_);
    if (!telemetry_writer_->write(&msg)) return Status::Internal("DDS write of telemetry failed");
    return Status::Ok();
  }

  // Kept samples of one run are in ascending seq order, so the acknowledged ones are at the
  // front unless samples of an older run (never acknowledged) are still ahead of them.
  void Trim(const TelemetryAck& ack) {
    std::lock_guard lock(mu_);
    auto covered = [&](const KeptSample& k) {
      return k.run_id == ack.run_id && k.sample.seq <= ack.acked_seq;
    };
    while (!kept_.empty() && covered(kept_.front())) kept_.pop_front();
    if (!kept_.empty() && kept_.front().run_id != ack.run_id) {
      kept_.erase(std::remove_if(kept_.begin(), kept_.end(), covered), kept_.end());
    }
  }

  // The telemetry writer's listener: a new furrowd reader gets every kept sample again.
  void on_publication_matched(fdds::DataWriter*,
                              const fdds::PublicationMatchedStatus& status) override {
    std::lock_guard lock(mu_);
    const bool was_up = link_up_;
    link_up_ = status.current_count > 0;
    if (was_up && !link_up_) link_lost_at_ = Clock::now();
    if (status.current_count_change > 0) {
      resend_all_ = true;
      cv_.notify_all();
    }
  }

  void ResendLoop() {
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options_.resend_after_s));
    std::unique_lock lock(mu_);
    while (!stop_) {
      cv_.wait_for(lock, period, [&] { return stop_ || resend_all_; });
      if (stop_) break;
      if (!link_up_) {  // the next match re-sends everything
        resend_all_ = false;
        continue;
      }
      const Clock::time_point now = Clock::now();
      std::vector<KeptSample> due;
      for (KeptSample& k : kept_) {
        if (resend_all_ || now - k.sent >= period) {
          k.sent = now;
          due.push_back(k);
        }
      }
      resend_all_ = false;
      lock.unlock();
      Resend(due);
      lock.lock();
    }
  }

  // Writes `due` as batches of one run each, pausing for acknowledgements between bursts.
  void Resend(const std::vector<KeptSample>& due) {
    int batches = 0;
    for (std::size_t i = 0; i < due.size() && !Stopping();) {
      TelemetryBatch batch{options_.robot_id, due[i].mission_id, due[i].run_id, {}};
      while (i < due.size() && due[i].run_id == batch.run_id &&
             batch.samples.size() < kResendBatchSamples) {
        batch.samples.push_back(due[i++].sample);
      }
      // A failed write leaves the samples kept; the next period sends them again.
      (void)Write(batch);
      if (++batches % kResendBurstBatches == 0) {
        telemetry_writer_->wait_for_acknowledgments(
            eprosima::fastrtps::Duration_t(kResendAckWaitS));
      }
    }
  }

  bool Stopping() {
    std::lock_guard lock(mu_);
    return stop_;
  }

  RobotLinkOptions options_;
  internal::TakeListener<msg::MissionOrder, MissionOrder> mission_listener_;
  internal::TakeListener<msg::Command, Command> command_listener_;
  internal::TakeListener<msg::TelemetryAck, TelemetryAck> ack_listener_;

  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* state_writer_ = nullptr;
  fdds::DataWriter* telemetry_writer_ = nullptr;

  std::mutex write_mu_;  // serialises telemetry_writer_->write (see Write)
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<KeptSample> kept_;  // oldest first
  int64_t dropped_ = 0;
  bool link_up_ = false;
  Clock::time_point link_lost_at_;  // creation, until the first match
  bool resend_all_ = false;
  bool stop_ = false;
  std::thread resender_;
};

}  // namespace

StatusOr<std::unique_ptr<RobotLink>> RobotLink::Create(const RobotLinkOptions& options,
                                                       RobotLinkCallbacks callbacks) {
  auto link = std::make_unique<RobotLinkImpl>(options, std::move(callbacks));
  Status st = link->Init();
  if (!st.ok()) return st;
  return std::unique_ptr<RobotLink>(std::move(link));
}

}  // namespace furrow::fleet
