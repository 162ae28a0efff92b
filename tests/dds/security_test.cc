// DDS Security on the fleet link: real participants on the loopback profile, certificates and
// signed documents from the real deploy/dds-security/make-certs.sh. A secured robot and furrowd
// exchange everything; a participant without a certificate hears and reaches nothing; a robot's
// identity cannot read or write another robot's partition; and furrowd drops what a writer says
// for a robot other than its partition's, secured or not.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dds/fleet_link.h"
#include "dds/robot_link.h"
#include "dds/security_certs.h"
#include "dds_common.h"
#include "furrow_fleetPubSubTypes.h"
#include "support/dds_domain.h"

namespace furrow::fleet {
namespace {

using furrow::testing::TestCerts;
using furrow::testing::TestDdsDomain;
using furrow::testing::WaitUntil;
using Clock = std::chrono::steady_clock;
namespace fdds = internal::fdds;

constexpr double kTimeoutS = 20;  // the handshake takes longer than plain discovery
// How long a secured peer is given to show anything it should not: several handshakes' time.
constexpr double kNothingArrivesS = 3;

DdsOptions Dds(const std::string& security_dir = "") {
  DdsOptions options;
  options.domain = TestDdsDomain();
  options.liveliness_lease_s = 1;
  options.security_dir = security_dir;
  return options;
}

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What furrowd's end has heard.
struct FleetRecorder {
  std::mutex mu;
  std::vector<RobotState> states;
  std::vector<std::string> alive;
  std::vector<TelemetryBatch> batches;
  std::vector<RejectedSample> rejected;

  FleetLinkCallbacks Callbacks() {
    FleetLinkCallbacks callbacks;
    callbacks.on_state = [this](const RobotState& s) {
      std::lock_guard lock(mu);
      states.push_back(s);
    };
    callbacks.on_robot_alive = [this](const std::string& id, bool up) {
      std::lock_guard lock(mu);
      if (up) alive.push_back(id);
    };
    callbacks.on_telemetry = [this](const TelemetryBatch& b) {
      std::lock_guard lock(mu);
      batches.push_back(b);
    };
    callbacks.on_rejected = [this](const RejectedSample& r) {
      std::lock_guard lock(mu);
      rejected.push_back(r);
    };
    return callbacks;
  }

  // Every robot id heard from, in states, liveliness and telemetry.
  std::vector<std::string> Heard() {
    std::lock_guard lock(mu);
    std::vector<std::string> ids = alive;
    for (const RobotState& s : states) ids.push_back(s.robot_id);
    for (const TelemetryBatch& b : batches) ids.push_back(b.robot_id);
    return ids;
  }
  bool HeardFrom(const std::string& id) {
    for (const std::string& heard : Heard()) {
      if (heard == id) return true;
    }
    return false;
  }
  bool HasBatchOf(const std::string& id) {
    std::lock_guard lock(mu);
    for (const TelemetryBatch& b : batches) {
      if (b.robot_id == id) return true;
    }
    return false;
  }
};

// A robot's end that records its orders.
struct RobotRecorder {
  std::mutex mu;
  std::vector<MissionOrder> missions;

  RobotLinkCallbacks Callbacks() {
    return {[this](const MissionOrder& m) {
              std::lock_guard lock(mu);
              missions.push_back(m);
            },
            nullptr};
  }
  std::size_t count() {
    std::lock_guard lock(mu);
    return missions.size();
  }
};

StatusOr<std::unique_ptr<RobotLink>> Robot(const std::string& id, const DdsOptions& dds,
                                           RobotRecorder* recorder) {
  RobotLinkOptions options;
  options.robot_id = id;
  options.dds = dds;
  return RobotLink::Create(options, recorder->Callbacks());
}

MissionOrder Order(const std::string& robot_id, int64_t mission_id) {
  MissionOrder order;
  order.robot_id = robot_id;
  order.mission_id = mission_id;
  order.dispatch_id = 1;
  return order;
}

std::vector<TelemetrySample> Samples(int64_t first_seq, int count) {
  std::vector<TelemetrySample> samples(count);
  for (int i = 0; i < count; ++i) samples[i].seq = first_seq + i;
  return samples;
}

// Seconds from creating robot `id`'s link to taking the mission `fleet` sent it before: the
// discovery (and with security the handshake) a robot's first order waits for.
double SecondsToFirstMission(FleetLink& fleet, const std::string& id, const DdsOptions& dds) {
  EXPECT_TRUE(fleet.SendMission(Order(id, 1)).ok());
  RobotRecorder heard;
  const Clock::time_point start = Clock::now();
  auto robot = Robot(id, dds, &heard);
  EXPECT_TRUE(robot.ok()) << robot.status().ToString();
  EXPECT_TRUE(WaitUntil([&] { return heard.count() == 1; }, kTimeoutS));
  return SecondsSince(start);
}

TEST(DdsSecurity, SecuredFleetAndRobotExchangeEverything) {
  TestCerts certs({"r1"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  double unsecured_s = 0;
  {
    auto plain = FleetLink::Create(Dds(), {});
    ASSERT_TRUE(plain.ok()) << plain.status().ToString();
    unsecured_s = SecondsToFirstMission(**plain, "plain", Dds());
  }
  FleetRecorder fleet_heard;
  auto fleet = FleetLink::Create(Dds(certs.dir()), fleet_heard.Callbacks());
  ASSERT_TRUE(fleet.ok()) << fleet.status().ToString();
  const double secured_s = SecondsToFirstMission(**fleet, "r1", Dds(certs.dir()));
  // Figures for the notes, not limits.
  std::printf(
      "[ measure  ] robot link created -> first mission taken: unsecured %.0f ms, "
      "secured %.0f ms\n",
      unsecured_s * 1000, secured_s * 1000);

  ASSERT_TRUE((*fleet)->SendMission(Order("r1", 7)).ok());
  RobotRecorder robot_heard;
  auto robot = Robot("r1", Dds(certs.dir()), &robot_heard);
  ASSERT_TRUE(robot.ok()) << robot.status().ToString();
  ASSERT_TRUE(WaitUntil([&] { return robot_heard.count() == 1; }, kTimeoutS));
  RobotState state;
  state.robot_id = "r1";
  state.mission_id = 7;
  ASSERT_TRUE((*robot)->PublishState(state).ok());
  ASSERT_TRUE(WaitUntil([&] { return fleet_heard.HeardFrom("r1"); }, kTimeoutS));
  ASSERT_TRUE((*robot)->SendTelemetry(7, Samples(0, 10)).ok());
  ASSERT_TRUE(WaitUntil([&] { return fleet_heard.HasBatchOf("r1"); }, kTimeoutS));
  ASSERT_TRUE((*fleet)->SendAck({"r1", 7, 9}).ok());
  EXPECT_TRUE(WaitUntil([&] { return (*robot)->unacked_samples() == 0; }, kTimeoutS));
  std::lock_guard lock(fleet_heard.mu);
  EXPECT_TRUE(fleet_heard.rejected.empty());
}

TEST(DdsSecurity, ParticipantWithoutCertificateHearsAndReachesNothing) {
  TestCerts certs({"r1", "r2"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  FleetRecorder fleet_heard;
  auto fleet = FleetLink::Create(Dds(certs.dir()), fleet_heard.Callbacks());
  ASSERT_TRUE(fleet.ok()) << fleet.status().ToString();
  RobotRecorder intruder_heard, r2_heard;
  auto intruder = Robot("r1", Dds(), &intruder_heard);  // no certificate, claims to be r1
  ASSERT_TRUE(intruder.ok()) << intruder.status().ToString();
  auto r2 = Robot("r2", Dds(certs.dir()), &r2_heard);  // the control: a secured robot
  ASSERT_TRUE(r2.ok()) << r2.status().ToString();
  ASSERT_TRUE((*fleet)->SendMission(Order("r1", 1)).ok());
  ASSERT_TRUE((*fleet)->SendMission(Order("r2", 2)).ok());

  RobotState state;
  state.robot_id = "r1";
  ASSERT_TRUE((*intruder)->PublishState(state).ok());
  state.robot_id = "r2";
  ASSERT_TRUE((*r2)->PublishState(state).ok());
  ASSERT_TRUE(WaitUntil([&] { return r2_heard.count() == 1; }, kTimeoutS));
  ASSERT_TRUE(WaitUntil([&] { return fleet_heard.HeardFrom("r2"); }, kTimeoutS));
  // The intruder keeps trying while the secured pair talks.
  const Clock::time_point start = Clock::now();
  int64_t seq = 0;
  while (SecondsSince(start) < kNothingArrivesS) {
    ASSERT_TRUE((*intruder)->SendTelemetry(1, Samples(seq, 5)).ok());
    ASSERT_TRUE((*r2)->SendTelemetry(2, Samples(seq, 5)).ok());
    seq += 5;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(fleet_heard.HasBatchOf("r2"));
  EXPECT_FALSE(fleet_heard.HeardFrom("r1"));
  EXPECT_EQ(intruder_heard.count(), 0u);
  EXPECT_FALSE((*intruder)->link_up());
}

// A raw participant authenticated as `identity`, for entities that RobotLink never makes.
class RawParticipant {
 public:
  RawParticipant(const std::string& security_dir, const std::string& identity) {
    DdsOptions options = Dds(security_dir);
    options.security_identity = identity;
    options.participant_name = "raw-" + identity;
    auto created = internal::CreateParticipant(options);
    EXPECT_TRUE(created.ok()) << created.status().ToString();
    if (created.ok()) participant_ = *created;
  }
  ~RawParticipant() { internal::DestroyParticipant(participant_); }

  bool ok() const { return participant_ != nullptr; }

  // A writer with the QoS the fleet link's readers match (nullptr when it is refused).
  fdds::DataWriter* Writer(const char* topic_name, const std::string& partition) {
    fdds::PublisherQos qos;
    qos.partition().push_back(partition.c_str());
    fdds::Publisher* publisher = participant_->create_publisher(qos);
    fdds::Topic* topic = Topic(topic_name);
    if (publisher == nullptr || topic == nullptr) return nullptr;
    const bool telemetry = std::string(topic_name) == internal::kTelemetryTopic;
    const bool state = std::string(topic_name) == internal::kStateTopic;
    return publisher->create_datawriter(topic, telemetry ? internal::TelemetryWriterQos()
                                               : state   ? internal::StateWriterQos(1)
                                                         : internal::OrderWriterQos());
  }

  fdds::DataReader* Reader(const char* topic_name, const std::string& partition) {
    fdds::SubscriberQos qos;
    qos.partition().push_back(partition.c_str());
    fdds::Subscriber* subscriber = participant_->create_subscriber(qos);
    fdds::Topic* topic = Topic(topic_name);
    if (subscriber == nullptr || topic == nullptr) return nullptr;
    return subscriber->create_datareader(topic, internal::OrderReaderQos());
  }

 private:
  // Each topic once per participant: Fast DDS refuses a second topic of the same name.
  fdds::Topic* Topic(const char* name) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    StatusOr<fdds::Topic*> topic = internal::CreateTopic(participant_, name);
    EXPECT_TRUE(topic.ok()) << topic.status().ToString();
    return topics_[name] = topic.ok() ? *topic : nullptr;
  }

  fdds::DomainParticipant* participant_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
};

TEST(DdsSecurity, RobotIdentityCannotUseAnotherRobotsPartition) {
  TestCerts certs({"r1", "r2"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  RawParticipant r1(certs.dir(), "robot.r1");
  ASSERT_TRUE(r1.ok());
  // Its own partition: allowed (so that the refusals below are the permissions' doing).
  EXPECT_NE(r1.Writer(internal::kTelemetryTopic, "robot.r1"), nullptr);
  EXPECT_NE(r1.Writer(internal::kStateTopic, "robot.r1"), nullptr);
  EXPECT_NE(r1.Reader(internal::kMissionTopic, "robot.r1"), nullptr);
  // Another robot's partition, every robot's, or a topic the other way round: refused.
  EXPECT_EQ(r1.Writer(internal::kTelemetryTopic, "robot.r2"), nullptr);
  EXPECT_EQ(r1.Writer(internal::kStateTopic, "robot.r2"), nullptr);
  EXPECT_EQ(r1.Writer(internal::kTelemetryTopic, "robot.*"), nullptr);
  EXPECT_EQ(r1.Reader(internal::kMissionTopic, "robot.r2"), nullptr);
  EXPECT_EQ(r1.Reader(internal::kMissionTopic, "robot.*"), nullptr);
  EXPECT_EQ(r1.Writer(internal::kMissionTopic, "robot.r1"), nullptr);
  EXPECT_EQ(r1.Reader(internal::kTelemetryTopic, "robot.r1"), nullptr);

  // The same through RobotLink: r1's certificate cannot be robot r2.
  RobotRecorder heard;
  DdsOptions as_r1 = Dds(certs.dir());
  as_r1.security_identity = "robot.r1";
  auto impostor = Robot("r2", as_r1, &heard);
  ASSERT_FALSE(impostor.ok());
  EXPECT_EQ(impostor.status().code(), StatusCode::kInternal) << impostor.status().ToString();
}

// A writer in partition robot.r1 publishes telemetry and state claiming robot r2, then r1's own:
// furrowd passes on r1's only, and reports the rest.
void ExpectSpoofedSamplesDropped(const std::string& security_dir) {
  FleetRecorder fleet_heard;
  auto fleet = FleetLink::Create(Dds(security_dir), fleet_heard.Callbacks());
  ASSERT_TRUE(fleet.ok()) << fleet.status().ToString();
  RawParticipant r1(security_dir, "robot.r1");
  ASSERT_TRUE(r1.ok());
  fdds::DataWriter* telemetry = r1.Writer(internal::kTelemetryTopic, "robot.r1");
  fdds::DataWriter* state = r1.Writer(internal::kStateTopic, "robot.r1");
  ASSERT_NE(telemetry, nullptr);
  ASSERT_NE(state, nullptr);
  ASSERT_TRUE(WaitUntil(
      [&] {
        fdds::PublicationMatchedStatus t, s;
        telemetry->get_publication_matched_status(t);
        state->get_publication_matched_status(s);
        return t.current_count > 0 && s.current_count > 0;
      },
      kTimeoutS));
  for (const char* claimed : {"r2", "r1"}) {  // in this order: r1's arrival is the barrier
    msg::TelemetryBatch batch = ToMsg(TelemetryBatch{claimed, 5, Samples(0, 3)});
    ASSERT_TRUE(telemetry->write(&batch));
    RobotState plain;
    plain.robot_id = claimed;
    msg::RobotState msg = ToMsg(plain);
    ASSERT_TRUE(state->write(&msg));
  }
  ASSERT_TRUE(WaitUntil([&] { return fleet_heard.HasBatchOf("r1"); }, kTimeoutS));
  ASSERT_TRUE(WaitUntil(
      [&] {
        std::lock_guard lock(fleet_heard.mu);
        return !fleet_heard.states.empty() && fleet_heard.rejected.size() == 2;
      },
      kTimeoutS));
  EXPECT_FALSE(fleet_heard.HeardFrom("r2"));
  std::lock_guard lock(fleet_heard.mu);
  for (const RejectedSample& r : fleet_heard.rejected) {
    EXPECT_EQ(r.claimed_robot_id, "r2");
    EXPECT_EQ(r.writer_partitions, "robot.r1");
    EXPECT_EQ(r.rejected_count, 1);
  }
  EXPECT_NE(fleet_heard.rejected[0].topic, fleet_heard.rejected[1].topic);
}

TEST(DdsSecurity, PayloadForAnotherRobotInOwnPartitionIsDropped) {
  TestCerts certs({"r1", "r2"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  ExpectSpoofedSamplesDropped(certs.dir());
}

TEST(FleetLink, PayloadForAnotherRobotIsDroppedWithoutSecurityToo) {
  ExpectSpoofedSamplesDropped("");
}

TEST(DdsSecurity, MissingOrRejectedFilesAreErrors) {
  TestCerts certs({"r1"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  FleetRecorder heard;
  auto missing_dir = FleetLink::Create(Dds(certs.dir() + "/nonexistent"), heard.Callbacks());
  ASSERT_FALSE(missing_dir.ok());
  EXPECT_EQ(missing_dir.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(missing_dir.status().message().find("nonexistent"), std::string::npos);

  // An identity with no certificate in the folder.
  RobotRecorder robot_heard;
  auto r9 = Robot("r9", Dds(certs.dir()), &robot_heard);
  ASSERT_FALSE(r9.ok());
  EXPECT_EQ(r9.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r9.status().message().find("robot.r9.cert.pem"), std::string::npos)
      << r9.status().ToString();

  std::filesystem::remove(certs.dir() + "/governance.p7s");
  auto no_governance = FleetLink::Create(Dds(certs.dir()), heard.Callbacks());
  ASSERT_FALSE(no_governance.ok());
  EXPECT_EQ(no_governance.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_governance.status().message().find("governance.p7s"), std::string::npos);

  // Present but not what it claims: a governance document nobody signed, and a certificate of
  // another identity CA. The plugins refuse them; creation fails cleanly.
  std::filesystem::copy_file(certs.dir() + "/governance.xml", certs.dir() + "/governance.p7s");
  auto unsigned_governance = FleetLink::Create(Dds(certs.dir()), heard.Callbacks());
  ASSERT_FALSE(unsigned_governance.ok());
  EXPECT_EQ(unsigned_governance.status().code(), StatusCode::kInternal);
  EXPECT_NE(unsigned_governance.status().message().find("DDS security"), std::string::npos);
}

TEST(DdsSecurity, CertificateOfAnotherCaIsRefused) {
  TestCerts certs({"r1"});
  TestCerts other({"r1"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  ASSERT_TRUE(other.ok()) << other.log();
  for (const char* name : {"robot.r1.cert.pem", "robot.r1.key.pem"}) {
    std::filesystem::copy_file(other.dir() + "/" + name, certs.dir() + "/" + name,
                               std::filesystem::copy_options::overwrite_existing);
  }
  RobotRecorder heard;
  auto robot = Robot("r1", Dds(certs.dir()), &heard);
  ASSERT_FALSE(robot.ok());
  EXPECT_EQ(robot.status().code(), StatusCode::kInternal) << robot.status().ToString();
}

}  // namespace
}  // namespace furrow::fleet
