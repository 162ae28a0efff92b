// The participant factory and the topic QoS: the one translation unit that knows transports.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>

#include "dds_common.h"
#include "furrow_fleetPubSubTypes.h"

namespace furrow::fleet::internal {
namespace {

using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

// Participant ids probed on 127.0.0.1 for discovery. Fast DDS's default of 4 reaches only the
// first four participants of a domain on the host; furrowd plus a fleet of simulated agents on
// one machine needs more. Each id costs one unicast announcement per period.
constexpr uint32_t kLoopbackPeerRange = 32;

// Without a participant lease shorter than Fast DDS's 20 s default, a robot would believe a
// SIGKILLed furrowd still matched for 20 s (link_up() and the re-send on a new match).
constexpr double kLoopbackParticipantLeaseS = 6.0;
constexpr double kLoopbackAnnouncementS = 1.0;

Locator_t Loopback() {
  Locator_t locator;  // kind UDPv4, port 0: Fast DDS fills in the domain's well-known port
  IPLocator::setIPv4(locator, 127, 0, 0, 1);
  return locator;
}

template <typename PubSubType>
Status Register(fdds::DomainParticipant* participant) {
  fdds::TypeSupport type(new PubSubType());
  if (type.register_type(participant) != ReturnCode::RETCODE_OK) {
    return Status::Internal("cannot register DDS type " + type.get_type_name());
  }
  return Status::Ok();
}

Status RegisterTypes(fdds::DomainParticipant* participant) {
  for (Status st : {Register<msg::MissionOrderPubSubType>(participant),
                    Register<msg::CommandPubSubType>(participant),
                    Register<msg::RobotStatePubSubType>(participant),
                    Register<msg::TelemetryBatchPubSubType>(participant),
                    Register<msg::TelemetryAckPubSubType>(participant)}) {
    if (!st.ok()) return st;
  }
  return Status::Ok();
}

const char* TypeNameOf(const std::string& topic) {
  if (topic == kMissionTopic) return "furrow::msg::MissionOrder";
  if (topic == kCommandTopic) return "furrow::msg::Command";
  if (topic == kAckTopic) return "furrow::msg::TelemetryAck";
  if (topic == kStateTopic) return "furrow::msg::RobotState";
  if (topic == kTelemetryTopic) return "furrow::msg::TelemetryBatch";
  return nullptr;
}

}  // namespace

fdds::DomainParticipantQos LoopbackParticipantQos(const std::string& name) {
  fdds::DomainParticipantQos qos;  // built-in defaults, not the factory's (XML-influenced) ones
  qos.name(name);
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  udp->maxInitialPeersRange = kLoopbackPeerRange;
  qos.transport().use_builtin_transports = false;  // no shared memory, no multicast sockets
  qos.transport().user_transports = {udp};

  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(Loopback());
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(Loopback());
  builtin.discovery_config.leaseDuration = Duration_t(kLoopbackParticipantLeaseS);
  builtin.discovery_config.leaseDuration_announcementperiod = Duration_t(kLoopbackAnnouncementS);
  qos.wire_protocol().default_unicast_locator_list.clear();
  qos.wire_protocol().default_unicast_locator_list.push_back(Loopback());
  qos.wire_protocol().default_multicast_locator_list.clear();
  return qos;
}

}  // namespace furrow::fleet::internal

namespace furrow::fleet {

// The public factory (dds/participant.h) on the internals above.
using internal::ReturnCode;
namespace fdds = eprosima::fastdds::dds;

StatusOr<fdds::DomainParticipant*> CreateParticipant(const DdsOptions& options) {
  // 232 is the highest domain whose well-known UDP ports fit below 65536.
  if (options.domain < 0 || options.domain > 232) {
    return Status::InvalidArgument("DDS domain must be in 0..232, got " +
                                   std::to_string(options.domain));
  }
  if (!(options.liveliness_lease_s > 0) || options.liveliness_lease_s > 3600) {
    return Status::InvalidArgument("liveliness lease must be in (0, 3600] s");
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (options.profile == "loopback") {
    qos = internal::LoopbackParticipantQos(options.participant_name);
  } else {
    // load_profiles() first, so that the reset below reads the XML default: loading a file
    // alone records its is_default_profile participant without making it the factory default.
    factory->load_profiles();
    if (factory->load_XML_profiles_file(options.profile) != ReturnCode::RETCODE_OK) {
      return Status::InvalidArgument("cannot load Fast DDS XML profiles file '" + options.profile +
                                     "' (a path, or \"loopback\")");
    }
    // Passing PARTICIPANT_QOS_DEFAULT itself resets the factory default to the XML default.
    factory->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT);
    qos = factory->get_default_participant_qos();
    if (!options.participant_name.empty()) qos.name(options.participant_name);
  }
  fdds::DomainParticipant* participant = factory->create_participant(options.domain, qos);
  if (participant == nullptr) {
    return Status::Internal("cannot create DDS participant on domain " +
                            std::to_string(options.domain) + " with profile " + options.profile);
  }
  Status st = internal::RegisterTypes(participant);
  if (!st.ok()) {
    DestroyParticipant(participant);
    return st;
  }
  return participant;
}

void DestroyParticipant(fdds::DomainParticipant* participant) {
  if (participant == nullptr) return;
  participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

}  // namespace furrow::fleet

namespace furrow::fleet::internal {

StatusOr<fdds::Topic*> CreateTopic(fdds::DomainParticipant* participant, const char* name) {
  const char* type = TypeNameOf(name);
  fdds::Topic* topic =
      type == nullptr ? nullptr : participant->create_topic(name, type, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) return Status::Internal(std::string("cannot create DDS topic ") + name);
  return topic;
}

namespace {

template <typename Qos>
void OrderQos(Qos* qos) {
  qos->reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos->durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos->history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos->history().depth = 1;
}

template <typename Qos>
void LivelinessQos(double lease_s, Qos* qos) {
  qos->liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos->liveliness().lease_duration = Duration_t(lease_s);
  // Asserting three times per lease keeps one lost announcement from marking a robot offline.
  qos->liveliness().announcement_period = Duration_t(lease_s / 3);
}

template <typename Qos>
void TelemetryQos(Qos* qos) {
  qos->reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos->durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos->history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos->history().depth = kTelemetryHistoryBatches;
}

}  // namespace

fdds::DataWriterQos OrderWriterQos() {
  fdds::DataWriterQos qos;
  OrderQos(&qos);
  return qos;
}

fdds::DataReaderQos OrderReaderQos() {
  fdds::DataReaderQos qos;
  OrderQos(&qos);
  return qos;
}

fdds::DataWriterQos StateWriterQos(double lease_s) {
  fdds::DataWriterQos qos = OrderWriterQos();
  LivelinessQos(lease_s, &qos);
  return qos;
}

fdds::DataReaderQos StateReaderQos(double lease_s) {
  fdds::DataReaderQos qos = OrderReaderQos();
  LivelinessQos(lease_s, &qos);
  return qos;
}

fdds::DataWriterQos TelemetryWriterQos() {
  fdds::DataWriterQos qos;
  TelemetryQos(&qos);
  return qos;
}

fdds::DataReaderQos TelemetryReaderQos() {
  fdds::DataReaderQos qos;
  TelemetryQos(&qos);
  return qos;
}

Status ValidateRobotId(const std::string& robot_id) {
  if (robot_id.empty() || robot_id.size() > 64) {
    return Status::InvalidArgument("robot id must have 1 to 64 characters");
  }
  for (char c : robot_id) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '-' || c == '_' || c == '.';
    if (!ok) {
      return Status::InvalidArgument("robot id '" + robot_id +
                                     "' may hold only letters, digits, '-', '_' and '.'");
    }
  }
  return Status::Ok();
}

std::string RobotPartition(const std::string& robot_id) {
  return "robot." + robot_id;
}

}  // namespace furrow::fleet::internal
