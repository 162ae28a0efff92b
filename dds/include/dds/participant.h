// DDS participant setup shared by furrowd and furrow-agent.
//
// Contract: `profile` "loopback" (the default everywhere in tests, examples and the quickstart)
// builds a participant that sends nothing off the machine: builtin transports off, UDPv4 bound to
// 127.0.0.1 with 127.0.0.1 initial peers (maxInitialPeersRange raised so that many participants
// on one host find each other), no multicast locators. Any other value is the path of a Fast DDS
// XML profiles file, whose default participant profile is used (LAN deployments: unicast peers
// or a discovery server). `domain` selects the DDS domain (0..232); each test run uses its own.
#pragma once

#include <string>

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

}  // namespace furrow::fleet
