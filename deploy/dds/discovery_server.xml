<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Opt-in discovery-server client profile (rimp run --discovery-server ADDR, or
  RIMP_DDS_PROFILE=discovery_server with RIMP_DISCOVERY_SERVER=IP:PORT). Start a server with
  `fastdds discovery -i 0 -l IP -p PORT` (fastdds-tools). The server address below is the
  default; rimp replaces it with RIMP_DISCOVERY_SERVER when set. Server prefix: server id 0.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rimp_udp_ds</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="rimp_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>rimp_udp_ds</transport_id></userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
