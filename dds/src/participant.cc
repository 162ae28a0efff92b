// The participant factory and the topic QoS: the one translation unit that knows transports.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "dds/robot_certificates.h"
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

// The properties that name the files of deploy/dds-security/make-certs.sh, and each file's name.
struct SecurityFile {
  const char* property;
  std::string name;
};

std::vector<SecurityFile> SecurityFilesOf(const std::string& identity) {
  return {{"dds.sec.auth.builtin.PKI-DH.identity_ca", "identity_ca.cert.pem"},
          {"dds.sec.auth.builtin.PKI-DH.identity_certificate", identity + ".cert.pem"},
          {"dds.sec.auth.builtin.PKI-DH.private_key", identity + ".key.pem"},
          {"dds.sec.access.builtin.Access-Permissions.permissions_ca", "permissions_ca.cert.pem"},
          {"dds.sec.access.builtin.Access-Permissions.governance", "governance.p7s"},
          {"dds.sec.access.builtin.Access-Permissions.permissions", "permissions.p7s"}};
}

// Turns on the three builtin security plugins with the files of options.security_dir; any
// dds.sec.* property already in `qos` (from an XML profile) is dropped first.
Status ApplySecurity(const DdsOptions& options, fdds::DomainParticipantQos* qos) {
  if (Status st = ValidateRobotId(options.security_identity); !st.ok()) {
    return Status::InvalidArgument("DDS security identity '" + options.security_identity +
                                   "': " + st.message());
  }
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::absolute(options.security_dir, ec);
  if (ec || !std::filesystem::is_directory(dir, ec)) {
    return Status::InvalidArgument("DDS security folder '" + options.security_dir +
                                   "' is not a directory (make it with "
                                   "deploy/dds-security/make-certs.sh)");
  }
  auto& properties = qos->properties().properties();
  properties.erase(std::remove_if(properties.begin(), properties.end(),
                                  [](const eprosima::fastrtps::rtps::Property& p) {
                                    return p.name().rfind("dds.sec.", 0) == 0;
                                  }),
                   properties.end());
  properties.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  properties.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  properties.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  for (const SecurityFile& file : SecurityFilesOf(options.security_identity)) {
    const std::filesystem::path path = dir / file.name;
    // The plugins would only fail participant creation without saying which file is missing.
    std::ifstream readable(path);
    if (!std::filesystem::is_regular_file(path, ec) || !readable) {
      return Status::InvalidArgument("DDS security: cannot read " + path.string() + " (" +
                                     file.property +
                                     "; make the folder with "
                                     "deploy/dds-security/make-certs.sh)");
    }
    properties.emplace_back(file.property, "file://" + path.string());
  }
  // The revocation list of `furrowd robot revoke`: the handshake refuses the certificates on it.
  const std::filesystem::path crl = dir / kIdentityCrlFile;
  if (std::filesystem::exists(crl, ec)) {
    properties.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", "file://" + crl.string());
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

StatusOr<fdds::DomainParticipant*> CreateParticipant(const DdsOptions& options,
                                                     fdds::DomainParticipantListener* listener) {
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
  const bool secured = !options.security_dir.empty();
  if (secured) {
    if (Status st = internal::ApplySecurity(options, &qos); !st.ok()) return st;
  }
  // Discovery callbacks reach a participant listener whatever the mask; the none() mask keeps
  // entity statuses (matches, liveliness) with the entities' own listeners.
  fdds::DomainParticipant* participant =
      factory->create_participant(options.domain, qos, listener, fdds::StatusMask::none());
  if (participant == nullptr) {
    std::string message = "cannot create DDS participant on domain " +
                          std::to_string(options.domain) + " with profile " + options.profile;
    if (secured) {
      message += " and DDS security as " + options.security_identity + " from " +
                 options.security_dir +
                 ": a certificate, key, governance or permissions document was rejected "
                 "(expired, not signed by the folder's CAs, or no grant for CN=" +
                 options.security_identity + "; Fast DDS's log line says which)";
    }
    return Status::Internal(message);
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
