// DDS Security on the fleet link: real participants on the loopback profile, certificates and
// signed documents from the real deploy/dds-security/make-certs.sh. A secured robot and furrowd
// exchange everything; a participant without a certificate hears and reaches nothing; a robot's
// identity cannot read or write another robot's partition; and furrowd drops what a writer says
// for a robot other than its partition's, secured or not. A robot enrolled later into the folder
// joins; once revoked and the fleet side reloaded, it is refused even with the files it kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds/fleet_link.h"
#include "dds/robot_certificates.h"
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
  std::vector<std::string> offline;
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
      (up ? alive : offline).push_back(id);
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
  bool WentOffline(const std::string& id) {
    std::lock_guard lock(mu);
    return std::find(offline.begin(), offline.end(), id) != offline.end();
  }
  bool HasStateOf(const std::string& id, int64_t mission_id) {
    std::lock_guard lock(mu);
    for (const RobotState& s : states) {
      if (s.robot_id == id && s.mission_id == mission_id) return true;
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
  bool Has(int64_t mission_id) {
    std::lock_guard lock(mu);
    for (const MissionOrder& m : missions) {
      if (m.mission_id == mission_id) return true;
    }
    return false;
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
  ASSERT_TRUE((*robot)->SendTelemetry(7, 7, Samples(0, 10)).ok());
  ASSERT_TRUE(WaitUntil([&] { return fleet_heard.HasBatchOf("r1"); }, kTimeoutS));
  ASSERT_TRUE((*fleet)->SendAck({"r1", 7, 7, 9}).ok());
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
    ASSERT_TRUE((*intruder)->SendTelemetry(1, 1, Samples(seq, 5)).ok());
    ASSERT_TRUE((*r2)->SendTelemetry(2, 2, Samples(seq, 5)).ok());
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
    msg::TelemetryBatch batch = ToMsg(TelemetryBatch{claimed, 5, 5, Samples(0, 3)});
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

// A copy of the security folder, as a robot keeps it: its files stay when the folder changes.
std::string CopyOfFolder(const std::string& dir, const std::string& name) {
  const std::string copy = std::filesystem::path(dir).parent_path().string() + "/" + name;
  std::filesystem::copy(dir, copy, std::filesystem::copy_options::recursive);
  return copy;
}

std::string FileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// One robot's exchange with the fleet: a state for `mission_id` heard by furrowd, the order for
// `mission_id` taken by the robot.
bool Exchanges(FleetLink& fleet, FleetRecorder& fleet_heard, RobotLink& robot,
               RobotRecorder& robot_heard, const std::string& id, int64_t mission_id) {
  RobotState state;
  state.robot_id = id;
  state.mission_id = mission_id;
  EXPECT_TRUE(robot.PublishState(state).ok());
  EXPECT_TRUE(fleet.SendMission(Order(id, mission_id)).ok());
  return WaitUntil(
      [&] { return fleet_heard.HasStateOf(id, mission_id) && robot_heard.Has(mission_id); },
      kTimeoutS);
}

TEST(DdsSecurity, EnrolledRobotJoinsAndRevokedRobotIsRefusedAfterReload) {
  TestCerts certs({"r1"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  // r1 keeps the files of before the enrollment: the re-signed permissions.p7s is not needed.
  const std::string r1_files = CopyOfFolder(certs.dir(), "r1-files");
  const std::string r1_cert = FileText(certs.dir() + "/robot.r1.cert.pem");
  auto enrolled = EnrollRobot(certs.dir(), "r3");
  ASSERT_TRUE(enrolled.ok()) << enrolled.status().ToString();
  EXPECT_EQ(enrolled->identity, "robot.r3");
  auto not_after = RobotCertificateNotAfter(certs.dir(), "r3");
  ASSERT_TRUE(not_after.ok()) << not_after.status().ToString();
  EXPECT_EQ(*not_after, enrolled->not_after);
  EXPECT_EQ(FileText(certs.dir() + "/robot.r1.cert.pem"), r1_cert);
  const std::string r3_files = CopyOfFolder(certs.dir(), "r3-files");

  FleetRecorder fleet_heard;
  auto fleet = FleetLink::Create(Dds(certs.dir()), fleet_heard.Callbacks());
  ASSERT_TRUE(fleet.ok()) << fleet.status().ToString();
  RobotRecorder r1_heard, r3_heard;
  auto r1 = Robot("r1", Dds(r1_files), &r1_heard);
  ASSERT_TRUE(r1.ok()) << r1.status().ToString();
  auto r3 = Robot("r3", Dds(r3_files), &r3_heard);
  ASSERT_TRUE(r3.ok()) << r3.status().ToString();
  ASSERT_TRUE(Exchanges(**fleet, fleet_heard, **r1, r1_heard, "r1", 1));
  ASSERT_TRUE(Exchanges(**fleet, fleet_heard, **r3, r3_heard, "r3", 3));

  auto revoked = RevokeRobot(certs.dir(), "r3");
  ASSERT_TRUE(revoked.ok()) << revoked.status().ToString();
  EXPECT_FALSE(std::filesystem::exists(certs.dir() + "/robot.r3.cert.pem"));
  EXPECT_EQ(RobotCertificateNotAfter(certs.dir(), "r3").status().code(), StatusCode::kNotFound);
  const Clock::time_point reloaded = Clock::now();
  ASSERT_TRUE((*fleet)->Reload().ok());

  // r1 works on, never reported offline; r3, running on with what it kept, hears nothing, is
  // heard no more, and is reported offline once the rejoin window ends.
  ASSERT_TRUE(Exchanges(**fleet, fleet_heard, **r1, r1_heard, "r1", 11));
  // A figure for the notes, not a limit.
  std::printf("[ measure  ] reload -> r1 authenticated again, state and order through: %.0f ms\n",
              SecondsSince(reloaded) * 1000);
  RobotState state;
  state.robot_id = "r3";
  state.mission_id = 13;
  ASSERT_TRUE((*r3)->PublishState(state).ok());
  ASSERT_TRUE((*r3)->SendTelemetry(13, 13, Samples(0, 5)).ok());
  ASSERT_TRUE((*fleet)->SendMission(Order("r3", 13)).ok());
  // A fresh participant from r3's kept files is refused too.
  RobotRecorder r3_again_heard;
  auto r3_again = Robot("r3", Dds(r3_files), &r3_again_heard);
  ASSERT_TRUE(r3_again.ok()) << r3_again.status().ToString();
  ASSERT_TRUE(WaitUntil([&] { return fleet_heard.WentOffline("r3"); }, kRejoinAfterReloadS + 5));
  EXPECT_GE(SecondsSince(reloaded), kRejoinAfterReloadS - 1);
  EXPECT_FALSE(fleet_heard.HasStateOf("r3", 13));
  EXPECT_FALSE(fleet_heard.HasBatchOf("r3"));
  EXPECT_FALSE(r3_heard.Has(13));
  EXPECT_EQ(r3_again_heard.count(), 0u);
  EXPECT_FALSE((*r3)->link_up());
  EXPECT_FALSE((*r3_again)->link_up());
  EXPECT_FALSE(fleet_heard.WentOffline("r1"));
  EXPECT_TRUE((*r1)->link_up());
  ASSERT_TRUE(Exchanges(**fleet, fleet_heard, **r1, r1_heard, "r1", 21));
}

TEST(DdsSecurity, ReEnrollingRevokesTheReplacedCertificate) {
  TestCerts certs({"r1"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  const std::string old_files = CopyOfFolder(certs.dir(), "r1-old");
  auto again = EnrollRobot(certs.dir(), "r1", {30, /*force=*/true});
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_TRUE(again->replaced);
  RobotRecorder heard;
  auto renewed = Robot("r1", Dds(certs.dir()), &heard);
  EXPECT_TRUE(renewed.ok()) << renewed.status().ToString();
  // Revoking the new one keeps the old one listed.
  ASSERT_TRUE(RevokeRobot(certs.dir(), "r1").ok());
  // The replaced certificate with the folder's revocation list: refused at participant creation.
  std::filesystem::copy_file(certs.dir() + "/" + kIdentityCrlFile,
                             old_files + "/" + kIdentityCrlFile);
  auto replaced = Robot("r1", Dds(old_files), &heard);
  ASSERT_FALSE(replaced.ok());
  EXPECT_EQ(replaced.status().code(), StatusCode::kInternal) << replaced.status().ToString();
}

TEST(DdsSecurity, EnrollAndRevokeRefuseBadRequests) {
  TestCerts certs({"r1"});
  ASSERT_TRUE(certs.ok()) << certs.log();
  const std::string r1_cert = FileText(certs.dir() + "/robot.r1.cert.pem");
  const std::string permissions = FileText(certs.dir() + "/permissions.p7s");
  auto expect_refused = [&](const StatusOr<EnrolledRobot>& result, StatusCode code,
                            const std::string& says) {
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status().code(), code) << result.status().ToString();
    EXPECT_NE(result.status().message().find(says), std::string::npos)
        << result.status().ToString();
  };
  expect_refused(EnrollRobot(certs.dir(), "r1"), StatusCode::kInvalidArgument, "already enrolled");
  expect_refused(EnrollRobot(certs.dir(), "r*"), StatusCode::kInvalidArgument, "may hold only");
  expect_refused(EnrollRobot(certs.dir(), ""), StatusCode::kInvalidArgument, "1 to 64");
  expect_refused(EnrollRobot(certs.dir(), "r4", {0, false}), StatusCode::kInvalidArgument,
                 "--days");
  // Nothing of the refused requests reached the folder.
  EXPECT_EQ(FileText(certs.dir() + "/robot.r1.cert.pem"), r1_cert);
  EXPECT_EQ(FileText(certs.dir() + "/permissions.p7s"), permissions);
  EXPECT_FALSE(std::filesystem::exists(certs.dir() + "/robot.r4.cert.pem"));

  const std::string robot_side = CopyOfFolder(certs.dir(), "robot-side");
  std::filesystem::remove_all(robot_side + "/ca");  // a robot's copy holds no CA keys
  expect_refused(EnrollRobot(robot_side, "r4"), StatusCode::kInvalidArgument,
                 "ca/identity_ca.key.pem");
  // The identity CA's key where the permissions CA's belongs.
  std::filesystem::create_directory(robot_side + "/ca");
  std::filesystem::copy_file(certs.dir() + "/ca/identity_ca.key.pem",
                             robot_side + "/ca/permissions_ca.key.pem");
  std::filesystem::copy_file(certs.dir() + "/ca/identity_ca.key.pem",
                             robot_side + "/ca/identity_ca.key.pem");
  expect_refused(EnrollRobot(robot_side, "r4"), StatusCode::kInvalidArgument,
                 "is not the key of permissions_ca.cert.pem");

  auto unknown = RevokeRobot(certs.dir(), "r9");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), StatusCode::kNotFound) << unknown.status().ToString();
  EXPECT_FALSE(std::filesystem::exists(certs.dir() + "/" + kIdentityCrlFile));
  EXPECT_EQ(RevokeRobot(certs.dir(), "r?").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace furrow::fleet
