<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Example Fast DDS profile for a farm Wi-Fi network, used with
    furrow-agent ... --dds-profile /etc/furrow/farm-unicast.xml --domain 7
  (the file's is_default_profile participant is the one Furrow uses).

  Farm Wi-Fi access points often drop or rate-limit multicast, so discovery here is unicast:
  each robot announces itself to furrowd's fixed address (192.168.50.10 below: replace it).
  furrowd learns each robot's address from that announcement and answers it, so furrowd's own
  copy of this file may list no peers at all (or the robots' addresses, for a faster start).
  Multicast locator lists stay empty: nothing is sent to 239.255.0.1.

  The participant lease is shortened from Fast DDS's 20 s so that a robot notices a lost
  furrowd (and re-sends its kept telemetry on the next match) sooner; robot liveliness itself
  comes from the robot-state topic's own lease (furrow-agent --liveliness-lease-s, at most furrowd's --robot-lease-s).

  Alternative for larger fleets or routed networks: a discovery server. Start one next to
  furrowd with `fastdds discovery -i 0 -l 192.168.50.10 -p 11811` (package fastdds-tools) and
  replace the <builtin> block below by:

      <builtin>
        <discovery_config>
          <discoveryProtocol>CLIENT</discoveryProtocol>
          <discoveryServersList>
            <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
              <metatrafficUnicastLocatorList>
                <locator><udpv4><address>192.168.50.10</address><port>11811</port></udpv4></locator>
              </metatrafficUnicastLocatorList>
            </RemoteServer>
          </discoveryServersList>
        </discovery_config>
      </builtin>

  (the prefix is the one `fastdds discovery -i 0` uses; furrowd is a client of the same server).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>farm_udp</transport_id>
      <type>UDPv4</type>
      <!-- Participants probed on each peer host: raise it past the number of participants
           one host runs (Fast DDS's default 4 reaches participant ids 0..3 only). -->
      <maxInitialPeersRange>16</maxInitialPeersRange>
      <!-- Uncomment to keep DDS on the Wi-Fi interface only (the robot's address):
      <interfaceWhiteList><address>192.168.50.21</address></interfaceWhiteList>
      -->
    </transport_descriptor>
  </transport_descriptors>

  <participant profile_name="farm_unicast_agent" is_default_profile="true">
    <rtps>
      <useBuiltinTransports>false</useBuiltinTransports>
      <userTransports>
        <transport_id>farm_udp</transport_id>
      </userTransports>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>6</sec></leaseDuration>
          <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
        </discovery_config>
        <!-- Where this robot listens for discovery: its own Wi-Fi address (replace it). Giving
             a unicast locator and no multicast one is what keeps Fast DDS from adding its
             default multicast discovery locator. -->
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>192.168.50.21</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>192.168.50.10</address></udpv4></locator>
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
</profiles>
