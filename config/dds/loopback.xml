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

  Real time: in a scenario with time.mode realtime and time.rt_priority > 0, every node appends
  a fragment to whichever configuration it uses (this one built in, or CYCLONEDDS_URI's; Cyclone
  merges the list in order) that runs Cyclone's threads SCHED_FIFO at rt_priority - 5 (at least
  1) - Cyclone 0.10.2's names: "recv", "dq.user", "dq.builtins", "tev" - and gives all receiving
  to "recv" (its dedicated "recvUC"/"recvMC" threads take no settings in 0.10.2):
    <Internal><MultipleReceiveThreads>false</MultipleReceiveThreads></Internal>
    <Threads>
      <Thread Name="recv"><Scheduling><Class>realtime</Class><Priority>75</Priority></Scheduling></Thread>
      ... likewise dq.user, dq.builtins, tev ...
    </Threads>
  A process that may not use SCHED_FIFO (no CAP_SYS_NICE, RLIMIT_RTPRIO too low) gets the plain
  configuration and logs one warning (Cyclone would abort on a thread it cannot create).
  Delivery is synchronous on the receive thread by default (Internal/
  SynchronousDeliveryPriorityThreshold 0, SynchronousDeliveryLatencyBound inf, and the testbed's
  writers have latency budget 0 and transport priority 0), so "dq.user" stays idle.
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
