<?xml version="1.0" encoding="UTF-8"?>
<!--
  heed across several hosts, multicast discovery on ONE chosen interface
  (deploy/MULTIHOST.md). Every process of a cell, on every host:
    HEED_DDS_INTERFACE=eth1 heed-planner --dds-config deploy/dds/multicast.xml --domain 7
  HEED_DDS_INTERFACE names the interface of the cell's network (required: there is
  no default, so the process refuses to start rather than multicast on whatever
  interface the host prefers). Only discovery (SPDP) is multicast, to Cyclone's
  usual group 239.255.0.1 on the domain's port; data goes unicast between the
  participants that found each other. One domain per robot cell: cells side by side
  use different domain ids, hence different ports, and never match.
  Multicast must reach every host of the cell (one L2 segment, or IGMP snooping and
  routing set up for 239.255.0.1); otherwise use unicast-peers.xml.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${HEED_DDS_INTERFACE:?names the interface of the robot cell network (deploy/MULTIHOST.md)}" multicast="true"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
      <EnableMulticastLoopback>true</EnableMulticastLoopback>
    </General>
    <Discovery>
      <ParticipantIndex>none</ParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
