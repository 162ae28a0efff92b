// Internals shared by FleetLink and RobotLink: topic names and QoS, robot id rules and a listener
// that takes samples and converts them; the participant factory itself is dds/participant.h.
//
// Contract: the QoS functions are the one place where the topic QoS of fleet_link.h is written
// down; both ends use them so they always match.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <functional>
#include <string>
#include <utility>

#include "convert.h"
#include "dds/participant.h"
#include "engine/status.h"

namespace furrow::fleet::internal {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

inline constexpr char kMissionTopic[] = "furrow/missions";
inline constexpr char kCommandTopic[] = "furrow/commands";
inline constexpr char kAckTopic[] = "furrow/telemetry_acks";
inline constexpr char kStateTopic[] = "furrow/robot_state";
inline constexpr char kTelemetryTopic[] = "furrow/telemetry";
inline constexpr int kTelemetryHistoryBatches = 64;

// The loopback profile's participant QoS (see participant.h).
fdds::DomainParticipantQos LoopbackParticipantQos(const std::string& name);

using fleet::CreateParticipant;  // dds/participant.h
using fleet::DestroyParticipant;

// The participant's topic of that name (its type was registered by CreateParticipant).
StatusOr<fdds::Topic*> CreateTopic(fdds::DomainParticipant* participant, const char* name);

// Missions, commands and acks: reliable, transient-local, keep-last 1 per robot.
fdds::DataWriterQos OrderWriterQos();
fdds::DataReaderQos OrderReaderQos();
// Robot state: as orders, plus automatic liveliness. Fast DDS watches a writer with the
// reader's requested lease, and matches only writers offering at most that lease: furrowd's
// lease is how soon it sees a robot offline, and a robot must offer no more.
fdds::DataWriterQos StateWriterQos(double lease_s);
fdds::DataReaderQos StateReaderQos(double lease_s);
// Telemetry: reliable, volatile, keep-last kTelemetryHistoryBatches.
fdds::DataWriterQos TelemetryWriterQos();
fdds::DataReaderQos TelemetryReaderQos();

// Robot ids go into partition names, where '*', '?' and '[' are wildcards: letters, digits,
// '-', '_' and '.' only, 1 to 64 characters.
Status ValidateRobotId(const std::string& robot_id);
std::string RobotPartition(const std::string& robot_id);  // "robot.<id>"
inline constexpr char kAllRobotsPartition[] = "robot.*";

// Takes every sample on data-available, converts it and passes it on with its SampleInfo.
// Samples that do not convert (a peer with another IDL version) and instance-state changes
// without data are skipped.
template <typename Msg, typename Plain>
class TakeListener : public fdds::DataReaderListener {
 public:
  using Handler = std::function<void(const Plain&, const fdds::SampleInfo&)>;
  explicit TakeListener(Handler handler) : handler_(std::move(handler)) {}

  void on_data_available(fdds::DataReader* reader) override {
    Msg msg;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&msg, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;
      Plain plain;
      if (FromMsg(msg, &plain).ok()) handler_(plain, info);
    }
  }

 private:
  Handler handler_;
};

}  // namespace furrow::fleet::internal
