<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Opt-in LAN profile (rimp run --lan, or RIMP_DDS_PROFILE=lan): UDPv4 on every interface with
  Fast DDS's standard multicast discovery; no shared memory, so the same runs behave alike on
  one host and across hosts. Never used by default: it multicasts on every network interface.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rimp_udp_lan</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>64</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="rimp_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>rimp_udp_lan</transport_id></userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
