<?xml version="1.0" encoding="UTF-8"?>
<!--
  heed across several hosts, unicast discovery (deploy/MULTIHOST.md). Use it with
  every process of one robot cell:
    heed-perception --dds-config deploy/dds/unicast-peers.xml --domain 7
    heed-twin --set transport.dds_config=deploy/dds/unicast-peers.xml --set transport.domain_id=7
  Cyclone expands the ${...} below from each process's environment:
    HEED_DDS_ADDRESS        this host's address on the cell's network (required on a
                            real network; the default keeps everything on loopback)
    HEED_DDS_PEER_TWIN, _PERCEPTION, _CONTROLLER, _PLANNER, _WEB, _TOOLS
                            the host (name or address) each process runs on; a peer
                            that is not there costs one small SPDP packet per interval
    HEED_DDS_MAX_PARTICIPANTS
                            participant indices probed on each peer (default 9: up to
                            ten heed processes or tools per host)
  No multicast at all: participants are found by sending SPDP to the peers' ports of
  participant indices 0..HEED_DDS_MAX_PARTICIPANTS, then data goes unicast. One
  domain per robot cell (the domain id sets the ports), so cells side by side on the
  same network never see each other.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="${HEED_DDS_ADDRESS:-127.0.0.1}" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <EnableMulticastLoopback>false</EnableMulticastLoopback>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>${HEED_DDS_MAX_PARTICIPANTS:-9}</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${HEED_DDS_PEER_TWIN:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_PERCEPTION:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_CONTROLLER:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_PLANNER:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_WEB:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_TOOLS:-127.0.0.1}"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
