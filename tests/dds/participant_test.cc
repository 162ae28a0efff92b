// The participant factory: what the loopback profile announces, XML profiles, bad options.
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fstream>
#include <mutex>
#include <string>

#include "dds/fleet_link.h"
#include "dds/robot_link.h"
#include "dds/security_certs.h"
#include "dds_common.h"
#include "support/dds_domain.h"

namespace furrow::fleet {
namespace {

using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
using furrow::testing::TestDdsDomain;
using furrow::testing::WaitUntil;
namespace fdds = internal::fdds;

// Records what a discovered participant announces about where it can be reached.
class DiscoveryRecorder : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*,
                                ParticipantDiscoveryInfo&& info) override {
    if (info.status != ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    if (info.info.m_participantName.to_string() != "probe") return;
    std::lock_guard lock(mu);
    seen = true;
    for (const auto& l : info.info.metatraffic_locators.unicast) unicast.push_back(Ip(l));
    for (const auto& l : info.info.default_locators.unicast) unicast.push_back(Ip(l));
    multicast_count = info.info.metatraffic_locators.multicast.size() +
                      info.info.default_locators.multicast.size();
  }

  static std::string Ip(const eprosima::fastrtps::rtps::Locator_t& l) {
    return IPLocator::toIPv4string(l);
  }

  std::mutex mu;
  bool seen = false;
  std::vector<std::string> unicast;
  std::size_t multicast_count = 0;
};

TEST(DdsParticipant, LoopbackAnnouncesOnlyLoopbackUnicast) {
  DiscoveryRecorder recorder;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* observer = factory->create_participant(
      TestDdsDomain(), internal::LoopbackParticipantQos("observer"), &recorder);
  ASSERT_NE(observer, nullptr);
  DdsOptions options;
  options.domain = TestDdsDomain();
  options.participant_name = "probe";
  StatusOr<fdds::DomainParticipant*> probe = internal::CreateParticipant(options);
  ASSERT_TRUE(probe.ok()) << probe.status().ToString();

  EXPECT_TRUE(WaitUntil(
      [&] {
        std::lock_guard lock(recorder.mu);
        return recorder.seen;
      },
      10));
  {
    std::lock_guard lock(recorder.mu);
    EXPECT_EQ(recorder.multicast_count, 0u);
    EXPECT_FALSE(recorder.unicast.empty());
    for (const std::string& ip : recorder.unicast) EXPECT_EQ(ip, "127.0.0.1");
  }
  const fdds::DomainParticipantQos qos = (*probe)->get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  EXPECT_TRUE(qos.wire_protocol().builtin.metatrafficMulticastLocatorList.empty());
  internal::DestroyParticipant(*probe);
  factory->delete_participant(observer);
}

// A loopback profile written as XML, with names unique in this process (Fast DDS keeps every
// loaded profile in one global table).
std::string WriteLoopbackXml(const std::string& name) {
  const std::string path =
      ::testing::TempDir() + "furrow_" + name + "_" + std::to_string(getpid()) + ".xml";
  std::ofstream(path) << R"(<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>)" << name
                      << R"(_udp</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      <maxInitialPeersRange>32</maxInitialPeersRange>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name=")"
                      << name << R"(" is_default_profile="true">
    <rtps>
      <name>)" << name << R"(</name>
      <useBuiltinTransports>false</useBuiltinTransports>
      <userTransports><transport_id>)"
                      << name << R"(_udp</transport_id></userTransports>
      <builtin>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
</profiles>
)";
  return path;
}

TEST(DdsParticipant, XmlProfileIsApplied) {
  DdsOptions options;
  options.domain = TestDdsDomain();
  options.profile = WriteLoopbackXml("xml_applied");
  StatusOr<fdds::DomainParticipant*> participant = internal::CreateParticipant(options);
  ASSERT_TRUE(participant.ok()) << participant.status().ToString();
  const fdds::DomainParticipantQos qos = (*participant)->get_qos();
  EXPECT_EQ(qos.name().to_string(), "xml_applied");
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.wire_protocol().builtin.initialPeersList.size(), 1u);
  internal::DestroyParticipant(*participant);
}

// A fleet on an XML profile sends one mission to a robot on the loopback profile, both secured
// with the certificates in `security_dir` when it is set.
void ExpectXmlFleetReachesLoopbackRobot(const std::string& profile_name,
                                        const std::string& robot_id,
                                        const std::string& security_dir) {
  std::mutex mu;
  std::vector<MissionOrder> missions;
  DdsOptions fleet_options;
  fleet_options.domain = TestDdsDomain();
  fleet_options.profile = WriteLoopbackXml(profile_name);
  fleet_options.security_dir = security_dir;
  StatusOr<std::unique_ptr<FleetLink>> fleet = FleetLink::Create(fleet_options, {});
  ASSERT_TRUE(fleet.ok()) << fleet.status().ToString();
  RobotLinkOptions robot_options;
  robot_options.robot_id = robot_id;
  robot_options.dds.domain = TestDdsDomain();
  robot_options.dds.security_dir = security_dir;
  StatusOr<std::unique_ptr<RobotLink>> robot =
      RobotLink::Create(robot_options, {[&](const MissionOrder& m) {
                                          std::lock_guard lock(mu);
                                          missions.push_back(m);
                                        },
                                        nullptr});
  ASSERT_TRUE(robot.ok()) << robot.status().ToString();
  MissionOrder order;
  order.robot_id = robot_id;
  order.mission_id = 7;
  ASSERT_TRUE((*fleet)->SendMission(order).ok());
  EXPECT_TRUE(WaitUntil(
      [&] {
        std::lock_guard lock(mu);
        return !missions.empty();
      },
      20));
}

TEST(DdsParticipant, FleetOnXmlProfileReachesRobotOnLoopback) {
  ExpectXmlFleetReachesLoopbackRobot("xml_fleet", "x1", "");
}

// DDS Security on top of an XML profile: the secured fleet on XML reaches a secured robot on
// the loopback profile, so the security properties survive the profile's QoS.
TEST(DdsParticipant, SecuredFleetOnXmlProfileReachesSecuredRobotOnLoopback) {
  furrow::testing::TestCerts certs({"x2"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  ExpectXmlFleetReachesLoopbackRobot("xml_secured_fleet", "x2", certs.dir());
}

TEST(DdsParticipant, BadProfileIsAnError) {
  DdsOptions options;
  options.domain = TestDdsDomain();
  options.profile = "/nonexistent/furrow-profile.xml";
  StatusOr<std::unique_ptr<FleetLink>> missing = FleetLink::Create(options, {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(missing.status().message().find("/nonexistent/furrow-profile.xml"), std::string::npos);

  options.profile = ::testing::TempDir() + "furrow_garbage_" + std::to_string(getpid()) + ".xml";
  std::ofstream(options.profile) << "<profiles><participant";
  EXPECT_FALSE(FleetLink::Create(options, {}).ok());
}

TEST(DdsParticipant, BadOptionsAreErrors) {
  DdsOptions options;
  options.domain = 233;
  EXPECT_EQ(FleetLink::Create(options, {}).status().code(), StatusCode::kInvalidArgument);
  options.domain = TestDdsDomain();
  options.liveliness_lease_s = 0;
  EXPECT_EQ(FleetLink::Create(options, {}).status().code(), StatusCode::kInvalidArgument);

  RobotLinkOptions robot;
  robot.dds.domain = TestDdsDomain();
  for (const char* id : {"", "a*b", "robot 1", "r/1"}) {
    robot.robot_id = id;
    EXPECT_EQ(RobotLink::Create(robot, {}).status().code(), StatusCode::kInvalidArgument) << id;
  }
}

// The deployment example must at least parse; it is never used to create a participant here,
// since its peers are farm addresses.
TEST(DdsParticipant, FarmExampleProfileParses) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(FURROW_SOURCE_DIR "/deploy/dds/farm-unicast.xml"),
            internal::ReturnCode::RETCODE_OK);
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(factory->get_participant_qos_from_profile("farm_unicast_agent", qos),
            internal::ReturnCode::RETCODE_OK);
  EXPECT_FALSE(qos.wire_protocol().builtin.initialPeersList.empty());
  EXPECT_TRUE(qos.wire_protocol().builtin.metatrafficMulticastLocatorList.empty());
}

TEST(DdsNames, CommandAndModeNames) {
  EXPECT_STREQ(CommandKindName(CommandKind::kCancel), "cancel");
  EXPECT_STREQ(CommandKindName(CommandKind::kResume), "resume");
  EXPECT_STREQ(RobotModeName(RobotMode::kIdle), "idle");
  EXPECT_STREQ(RobotModeName(RobotMode::kCancelled), "cancelled");
}

}  // namespace
}  // namespace furrow::fleet
