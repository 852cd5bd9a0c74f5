<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile for many ROS 2 processes on ONE host (booby_inspection), used with
  ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and FASTRTPS_DEFAULT_PROFILES_FILE=<this file>.

  With LOCALHOST discovery a participant announces itself on 127.0.0.1 to the unicast
  discovery ports of participant ids 0..31 only (Fast DDS 2.14, measured), so on one
  ROS_DOMAIN_ID the participants beyond the 32nd never discover each other. This profile
  replaces the builtin transports by one UDPv4 transport bound to the loopback interface
  only (no shared memory, nothing leaves the host) that probes participant ids 0..119.
  Ports: 7400 + 250 * domain + 10 + 2 * id; keep 7400 + 250 * domain + 250 below 32768
  (domains 0..100) so that no participant port falls into Linux's ephemeral range.
  booby-inspection mission sets it by default (not with its shm option).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>booby_udp_localhost</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>120</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="booby_localhost" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>booby_udp_localhost</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
