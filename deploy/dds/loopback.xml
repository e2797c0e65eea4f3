<?xml version="1.0" encoding="UTF-8"?>
<!--
  heed's default Cyclone DDS configuration: every byte stays on the loopback
  interface. Applied by heed's DDS transport itself (dds_create_domain), never via
  CYCLONEDDS_URI, so no heed process ever runs on Cyclone's built-in default (which
  multicasts SPDP on the main network interface).

  - one interface, 127.0.0.1 (lo), and no multicast anywhere;
  - unicast discovery: SPDP goes to the peer 127.0.0.1 on the ports of participant
    indices 0..MaxAutoParticipantIndex, so up to that many heed processes (each
    domain instance takes one index) find each other on one host;
  - Cyclone still binds its unicast sockets to INADDR_ANY, but it only ever sends
    to the locators it learns, all of which are 127.0.0.1.
  `ddsperf` and other Cyclone tools can use the same file via CYCLONEDDS_URI.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
      <EnableMulticastLoopback>false</EnableMulticastLoopback>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>80</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
