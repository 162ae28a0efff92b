// DDS participant setup shared by furrowd and furrow-agent.
//
// Contract: `profile` "loopback" (the default everywhere in tests, examples and the quickstart)
// builds a participant that sends nothing off the machine: builtin transports off, UDPv4 bound to
// 127.0.0.1 with 127.0.0.1 initial peers (maxInitialPeersRange raised so that many participants
// on one host find each other), no multicast locators. Any other value is the path of a Fast DDS
// XML profiles file, whose default participant profile is used (LAN deployments: unicast peers
// or a discovery server). `domain` selects the DDS domain (0..232); each test run uses its own.
// CreateParticipant() returns a participant built so, with every furrow fleet type registered,
// or a Status naming the problem (bad domain or lease, unreadable XML profile, creation
// failure); DestroyParticipant() deletes one with all its entities (nullptr: nothing). Callers
// that add their own topics (the ROS 2 backend) use it so that every participant of a
// deployment has the same transports.
// DDS Security: a non-empty `security_dir` (the folder deploy/dds-security/make-certs.sh wrote)
// turns on builtin.PKI-DH (authentication), builtin.Access-Permissions and builtin.AES-GCM-GMAC
// (encryption) with either profile, the participant authenticating as `security_identity`
// (DIR/<identity>.cert.pem and .key.pem; FleetLink uses "furrowd", RobotLink "robot.<id>" when
// it is empty). When DIR/identity_ca.crl.pem exists (furrowd robot revoke writes it), the
// handshake also refuses every certificate on that revocation list; the list is read when the
// participant is made. Any security property the XML profile set is replaced. Every file must be a
// readable regular file before the participant is made (kInvalidArgument naming it otherwise); a
// certificate, key or document that the plugins reject is kInternal. A secured participant talks
// only to participants of the same CAs whose grants allow it, an unsecured one to none of them.
// `listener` (not owned, outliving the participant) gets the participant's discovery callbacks.
#pragma once

#include <string>

#include "engine/status.h"

// Declared only: the Fast DDS headers stay out of this one.
namespace eprosima::fastdds::dds {
class DomainParticipant;
class DomainParticipantListener;
}  // namespace eprosima::fastdds::dds

namespace furrow::fleet {

struct DdsOptions {
  std::string profile = "loopback";
  int domain = 0;
  std::string participant_name;  // shown by DDS tools, e.g. "furrowd" or "agent-r1"
  // Robot liveliness lease. FleetLink: furrowd sees a robot offline this long after it stops
  // asserting, and accepts only robots offering at most this lease. RobotLink: the lease the
  // robot offers (so it must not exceed furrowd's).
  double liveliness_lease_s = 2.0;
  std::string security_dir;       // "" = DDS Security off
  std::string security_identity;  // the certificate's name in security_dir, e.g. "robot.r1"
};

StatusOr<eprosima::fastdds::dds::DomainParticipant*> CreateParticipant(
    const DdsOptions& options,
    eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr);
void DestroyParticipant(eprosima::fastdds::dds::DomainParticipant* participant);

}  // namespace furrow::fleet
