// FleetLink: furrowd's participant, one publisher per robot, readers on "robot.*" that pass on
// only what a robot says for itself.
#include "dds/fleet_link.h"

#include <chrono>
#include <condition_variable>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include "dds_common.h"

namespace furrow::fleet {
namespace {

using eprosima::fastrtps::rtps::GUID_t;
using eprosima::fastrtps::rtps::WriterDiscoveryInfo;
using internal::fdds::InstanceHandle_t;
namespace fdds = internal::fdds;

constexpr int64_t kRejectReportEvery = 100;

// The partitions of every writer the participant discovered. Fast DDS announces a remote
// writer here before it pairs the writer with the local readers, so a sample's writer is
// always known by the time the sample is taken.
class WriterPartitions : public fdds::DomainParticipantListener {
 public:
  explicit WriterPartitions(std::function<void(const RejectedSample&)> on_rejected)
      : on_rejected_(std::move(on_rejected)) {}

  void on_publisher_discovery(fdds::DomainParticipant*, WriterDiscoveryInfo&& info) override {
    const GUID_t guid = info.info.guid();
    std::lock_guard lock(mu_);
    if (info.status == WriterDiscoveryInfo::REMOVED_WRITER) {
      partitions_.erase(guid);
      rejected_.erase({guid, kStateSlot});
      rejected_.erase({guid, kTelemetrySlot});
    } else {
      partitions_[guid] = info.info.m_qos.m_partition.getNames();
    }
  }

  // Forgets every writer (those of a participant about to be deleted).
  void Clear() {
    std::lock_guard lock(mu_);
    partitions_.clear();
    rejected_.clear();
  }

  // True when the sample's writer publishes in "robot.<robot_id>" and no other partition;
  // reports the sample to on_rejected otherwise.
  bool Accept(const char* topic, const std::string& robot_id, const fdds::SampleInfo& info) {
    const GUID_t writer = info.sample_identity.writer_guid();
    const bool telemetry = std::string(topic) == internal::kTelemetryTopic;
    RejectedSample rejected;
    {
      std::lock_guard lock(mu_);
      auto it = partitions_.find(writer);
      const std::string own = internal::RobotPartition(robot_id);
      if (it != partitions_.end() && it->second.size() == 1 && it->second[0] == own) return true;
      int64_t& count = rejected_[{writer, telemetry ? kTelemetrySlot : kStateSlot}];
      ++count;
      if (!on_rejected_ || (count - 1) % kRejectReportEvery != 0) return false;
      rejected.topic = topic;
      rejected.claimed_robot_id = robot_id;
      rejected.rejected_count = count;
      if (it != partitions_.end()) {
        for (const std::string& name : it->second) {
          if (!rejected.writer_partitions.empty()) rejected.writer_partitions += ",";
          rejected.writer_partitions += name;
        }
      }
    }
    on_rejected_(rejected);
    return false;
  }

 private:
  static constexpr int kStateSlot = 0;
  static constexpr int kTelemetrySlot = 1;

  const std::function<void(const RejectedSample&)> on_rejected_;
  std::mutex mu_;
  std::map<GUID_t, std::vector<std::string>> partitions_;
  std::map<std::pair<GUID_t, int>, int64_t> rejected_;
};

// Which robots are alive, from the state writers' liveliness. A robot is alive while at least
// one of its state writers is (a restarted agent may match before the old one's lease ends).
class AliveTracker {
 public:
  explicit AliveTracker(std::function<void(const std::string&, bool)> notify)
      : notify_(std::move(notify)) {}

  // A sample from `writer` carried `robot_id`.
  void Seen(const InstanceHandle_t& writer, const std::string& robot_id) {
    std::lock_guard lock(mu_);
    writer_robot_[writer] = robot_id;
    MarkAlive(writer, robot_id);
  }

  void LivelinessRegained(const InstanceHandle_t& writer) {
    std::lock_guard lock(mu_);
    auto it = writer_robot_.find(writer);
    if (it != writer_robot_.end()) MarkAlive(writer, it->second);
  }

  // The reader is about to be recreated: every robot alive now is rejoining, reported neither
  // offline while its writers match again nor online when they have.
  void BeginRejoin() {
    std::lock_guard lock(mu_);
    for (const auto& [robot_id, alive] : alive_writers_) {
      if (!alive.empty()) rejoining_.insert(robot_id);
    }
    alive_writers_.clear();
  }

  // The robots still rejoining are offline.
  void EndRejoin() {
    std::lock_guard lock(mu_);
    for (const std::string& robot_id : rejoining_) {
      if (notify_) notify_(robot_id, false);
    }
    rejoining_.clear();
  }

  // The writer's lease expired (forget = false) or it is gone (forget = true).
  void Lost(const InstanceHandle_t& writer, bool forget) {
    std::lock_guard lock(mu_);
    auto it = writer_robot_.find(writer);
    if (it == writer_robot_.end()) return;
    const std::string robot_id = it->second;
    if (forget) writer_robot_.erase(it);
    std::set<InstanceHandle_t>& alive = alive_writers_[robot_id];
    if (alive.erase(writer) > 0 && alive.empty() && notify_) notify_(robot_id, false);
  }

 private:
  void MarkAlive(const InstanceHandle_t& writer, const std::string& robot_id) {
    std::set<InstanceHandle_t>& alive = alive_writers_[robot_id];
    bool was_alive = !alive.empty();
    alive.insert(writer);
    if (!was_alive && rejoining_.erase(robot_id) == 0 && notify_) notify_(robot_id, true);
  }

  std::function<void(const std::string&, bool)> notify_;
  // Held while notifying, so that alive/offline calls for a robot arrive in order.
  std::mutex mu_;
  std::map<InstanceHandle_t, std::string> writer_robot_;
  std::map<std::string, std::set<InstanceHandle_t>> alive_writers_;
  std::set<std::string> rejoining_;
};

class StateListener : public internal::TakeListener<msg::RobotState, RobotState> {
 public:
  StateListener(AliveTracker* tracker, WriterPartitions* writers,
                std::function<void(const RobotState&)> on_state)
      : TakeListener([this](const RobotState& state, const fdds::SampleInfo& info) {
          if (!writers_->Accept(internal::kStateTopic, state.robot_id, info)) return;
          tracker_->Seen(info.publication_handle, state.robot_id);
          if (on_state_) on_state_(state);
        }),
        tracker_(tracker),
        writers_(writers),
        on_state_(std::move(on_state)) {}

  void on_liveliness_changed(fdds::DataReader*,
                             const fdds::LivelinessChangedStatus& status) override {
    if (status.not_alive_count_change > 0) tracker_->Lost(status.last_publication_handle, false);
    if (status.alive_count_change > 0) tracker_->LivelinessRegained(status.last_publication_handle);
  }

  // A writer that leaves gracefully (its participant deleted) is unmatched at once, before
  // any lease runs out.
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& status) override {
    if (status.current_count_change < 0) tracker_->Lost(status.last_publication_handle, true);
  }

 private:
  AliveTracker* tracker_;
  WriterPartitions* writers_;
  std::function<void(const RobotState&)> on_state_;
};

class FleetLinkImpl final : public FleetLink {
 public:
  FleetLinkImpl(const DdsOptions& options, FleetLinkCallbacks callbacks)
      : options_(WithDefaults(options)),
        writers_(std::move(callbacks.on_rejected)),
        tracker_(std::move(callbacks.on_robot_alive)),
        state_listener_(&tracker_, &writers_, std::move(callbacks.on_state)),
        telemetry_listener_([this, on_telemetry = std::move(callbacks.on_telemetry)](
                                const TelemetryBatch& batch, const fdds::SampleInfo& info) {
          if (!writers_.Accept(internal::kTelemetryTopic, batch.robot_id, info)) return;
          if (on_telemetry) on_telemetry(batch);
        }) {}

  ~FleetLinkImpl() override {
    {
      std::lock_guard lock(rejoin_mu_);
      stopping_ = true;
    }
    rejoin_cv_.notify_all();
    if (rejoin_thread_.joinable()) rejoin_thread_.join();
    internal::DestroyParticipant(participant_);
  }

  Status Init() {
    StatusOr<fdds::DomainParticipant*> participant =
        internal::CreateParticipant(options_, &writers_);
    if (!participant.ok()) return participant.status();
    participant_ = *participant;
    for (auto [name, topic] : {std::pair{internal::kMissionTopic, &mission_topic_},
                               std::pair{internal::kCommandTopic, &command_topic_},
                               std::pair{internal::kAckTopic, &ack_topic_},
                               std::pair{internal::kStateTopic, &state_topic_},
                               std::pair{internal::kTelemetryTopic, &telemetry_topic_}}) {
      StatusOr<fdds::Topic*> created = internal::CreateTopic(participant_, name);
      if (!created.ok()) return created.status();
      *topic = *created;
    }
    fdds::SubscriberQos sub_qos;
    sub_qos.partition().push_back(internal::kAllRobotsPartition);
    subscriber_ = participant_->create_subscriber(sub_qos);
    if (subscriber_ == nullptr) return Status::Internal("cannot create DDS subscriber");
    if (subscriber_->create_datareader(state_topic_,
                                       internal::StateReaderQos(options_.liveliness_lease_s),
                                       &state_listener_) == nullptr ||
        subscriber_->create_datareader(telemetry_topic_, internal::TelemetryReaderQos(),
                                       &telemetry_listener_) == nullptr) {
      return Status::Internal("cannot create DDS readers for robot state and telemetry");
    }
    return Status::Ok();
  }

  Status SendMission(const MissionOrder& order) override {
    return Write(order.robot_id, &RobotWriters::mission, ToMsg(order));
  }
  Status RetractMission(const std::string& robot_id) override {
    std::lock_guard lock(writers_mu_);
    auto it = robots_.find(robot_id);
    if (it == robots_.end()) return Status::Ok();
    msg::MissionOrder key;
    key.robot_id(robot_id);
    if (it->second.mission->dispose(&key, InstanceHandle_t()) != internal::ReturnCode::RETCODE_OK) {
      return Status::Internal("DDS dispose of robot " + robot_id + "'s order failed");
    }
    return Status::Ok();
  }
  Status SendCommand(const Command& command) override {
    return Write(command.robot_id, &RobotWriters::command, ToMsg(command));
  }
  Status SendAck(const TelemetryAck& ack) override {
    return Write(ack.robot_id, &RobotWriters::ack, ToMsg(ack));
  }

  Status Reload() override {
    std::lock_guard lock(writers_mu_);
    tracker_.BeginRejoin();
    // The old participant goes first: both would share the listeners, and the old one's
    // removals would erase what the new one discovers.
    internal::DestroyParticipant(participant_);
    participant_ = nullptr;
    robots_.clear();
    writers_.Clear();
    Status st = Init();
    if (!st.ok()) {
      internal::DestroyParticipant(participant_);
      participant_ = nullptr;
    }
    ArmRejoinDeadline();
    return st;
  }

 private:
  static DdsOptions WithDefaults(DdsOptions options) {
    if (options.participant_name.empty()) options.participant_name = "furrowd";
    if (options.security_identity.empty()) options.security_identity = "furrowd";
    return options;
  }

  struct RobotWriters {
    fdds::DataWriter* mission = nullptr;
    fdds::DataWriter* command = nullptr;
    fdds::DataWriter* ack = nullptr;
  };

  void ArmRejoinDeadline() {
    std::lock_guard lock(rejoin_mu_);
    rejoin_deadline_ = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(kRejoinAfterReloadS));
    if (!rejoin_thread_.joinable()) rejoin_thread_ = std::thread([this] { RejoinLoop(); });
    rejoin_cv_.notify_all();
  }

  // Ends each reload's rejoin window at its deadline (a later reload moves the deadline).
  void RejoinLoop() {
    std::unique_lock lock(rejoin_mu_);
    while (!stopping_) {
      if (!rejoin_deadline_) {
        rejoin_cv_.wait(lock, [&] { return stopping_ || rejoin_deadline_; });
        continue;
      }
      const std::chrono::steady_clock::time_point due = *rejoin_deadline_;
      if (rejoin_cv_.wait_until(lock, due, [&] { return stopping_ || rejoin_deadline_ != due; })) {
        continue;
      }
      rejoin_deadline_.reset();
      lock.unlock();
      tracker_.EndRejoin();
      lock.lock();
    }
  }

  template <typename Msg>
  Status Write(const std::string& robot_id, fdds::DataWriter* RobotWriters::*which, Msg msg) {
    Status st = internal::ValidateRobotId(robot_id);
    if (!st.ok()) return st;
    std::lock_guard lock(writers_mu_);
    StatusOr<RobotWriters*> writers = WritersFor(robot_id);
    if (!writers.ok()) return writers.status();
    if (!((*writers)->*which)->write(&msg)) {
      return Status::Internal("DDS write to robot " + robot_id + " failed");
    }
    return Status::Ok();
  }

  // The robot's publisher, in partition "robot.<id>", made on first use. writers_mu_ held.
  StatusOr<RobotWriters*> WritersFor(const std::string& robot_id) {
    auto it = robots_.find(robot_id);
    if (it != robots_.end()) return &it->second;
    if (participant_ == nullptr) {
      return Status::Internal("the fleet link has no DDS participant (its reload failed)");
    }
    fdds::PublisherQos pub_qos;
    pub_qos.partition().push_back(internal::RobotPartition(robot_id).c_str());
    fdds::Publisher* publisher = participant_->create_publisher(pub_qos);
    if (publisher == nullptr) return Status::Internal("cannot create DDS publisher");
    RobotWriters writers;
    writers.mission = publisher->create_datawriter(mission_topic_, internal::OrderWriterQos());
    writers.command = publisher->create_datawriter(command_topic_, internal::OrderWriterQos());
    writers.ack = publisher->create_datawriter(ack_topic_, internal::OrderWriterQos());
    if (writers.mission == nullptr || writers.command == nullptr || writers.ack == nullptr) {
      publisher->delete_contained_entities();
      participant_->delete_publisher(publisher);
      return Status::Internal("cannot create DDS writers for robot " + robot_id);
    }
    return &robots_.emplace(robot_id, writers).first->second;
  }

  const DdsOptions options_;
  // Listeners outlive the participant (destroyed in the destructor body, before members).
  WriterPartitions writers_;
  AliveTracker tracker_;
  StateListener state_listener_;
  internal::TakeListener<msg::TelemetryBatch, TelemetryBatch> telemetry_listener_;

  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Topic* mission_topic_ = nullptr;
  fdds::Topic* command_topic_ = nullptr;
  fdds::Topic* ack_topic_ = nullptr;
  fdds::Topic* state_topic_ = nullptr;
  fdds::Topic* telemetry_topic_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;

  std::mutex writers_mu_;  // also held by Reload(), so that no write meets a half-made link
  std::map<std::string, RobotWriters> robots_;

  std::mutex rejoin_mu_;
  std::condition_variable rejoin_cv_;
  std::optional<std::chrono::steady_clock::time_point> rejoin_deadline_;
  bool stopping_ = false;
  std::thread rejoin_thread_;  // made by the first Reload()
};

}  // namespace

StatusOr<std::unique_ptr<FleetLink>> FleetLink::Create(const DdsOptions& options,
                                                       FleetLinkCallbacks callbacks) {
  auto link = std::make_unique<FleetLinkImpl>(options, std::move(callbacks));
  Status st = link->Init();
  if (!st.ok()) return st;
  return std::unique_ptr<FleetLink>(std::move(link));
}

}  // namespace furrow::fleet
