<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Default participant profile: UDPv4 on 127.0.0.1 only, no shared memory, no multicast. The
  secure profile (RIMP_DDS_PROFILE=secure) is this transport with DDS Security added in code
  (common/dds/src/node.cpp, files from deploy/security/make_pki.sh).
  Discovery is unicast to the well-known ports of participant ids 0..63 on 127.0.0.1
  (maxInitialPeersRange: with Fast DDS's default of 4, a fifth process on the domain is never
  found). A custom metatraffic unicast locator stops Fast DDS from opening its default
  multicast discovery locator, which would otherwise be joined on every interface.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rimp_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>64</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="rimp_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>rimp_udp_loopback</transport_id></userTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements><count>5</count><period><nanosec>100000000</nanosec></period></initialAnnouncements>
          </discovery_config>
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
</dds>
