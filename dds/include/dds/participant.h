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
#pragma once

#include <string>

#include "engine/status.h"

// Declared only: the Fast DDS headers stay out of this one.
namespace eprosima::fastdds::dds {
class DomainParticipant;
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
};

StatusOr<eprosima::fastdds::dds::DomainParticipant*> CreateParticipant(const DdsOptions& options);
void DestroyParticipant(eprosima::fastdds::dds::DomainParticipant* participant);

}  // namespace furrow::fleet
