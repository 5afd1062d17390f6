<?xml version="1.0" encoding="UTF-8"?>
<!--
  Loopback-only Cyclone DDS configuration for the testbed: every node runs on this host and
  nothing leaves it. SPDP discovery by multicast on "lo", data by unicast on "lo", no fixed
  participant index (any number of participants per domain). Domain Id="any" applies it to
  whatever domain id a node is given.

  Nodes use the same configuration built in (hil::dds::kLoopbackConfig) when CYCLONEDDS_URI is
  unset or empty; point CYCLONEDDS_URI at this file (file:///path/to/loopback.xml) or at a copy
  to change it, e.g. to raise tracing:
    <Tracing><Verbosity>config</Verbosity><OutputFile>cdds.log</OutputFile></Tracing>
-->
<CycloneDDS>
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>none</ParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
