<?xml version="1.0" encoding="UTF-8" ?>
<!--
  hilnet default participant profile: loopback only, no multicast.
  Builtin transports are off; UDPv4 may use 127.0.0.1 only. No shared-memory
  transport: a SIGKILLed peer can leave its mutex in /dev/shm locked, and the
  plant that next takes it aborts (Fast DDS 2.9); over UDP a dead peer is only
  silent (docs/security.md, "Dead peers").
  Discovery goes unicast to 127.0.0.1 (initial peers); maxInitialPeersRange is
  raised from its default of 4 so that more than four local participants find
  each other. The metatraffic unicast locator replaces the default multicast one.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>hilnet_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>64</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="hilnet_loopback" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>hilnet_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
