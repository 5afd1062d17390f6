# Loss of bus A on a spacecraft with redundant CAN buses (ECSS-E-ST-50-15C style), while the
# walking-skeleton spacecraft damps its rate:
#  - 20 s: bus A's medium dies (a cut harness): no frame passes on it. On SocketCAN the interface
#    goes down, on the userspace bus the server loses every frame. Bus A is nominal: it carried
#    the SYNC, the PDOs and the gateway's heartbeat; the devices' heartbeats go out on both;
#  - the gateway sees each device's heartbeat stop on bus A while it goes on on bus B: the bus,
#    not the devices (bus_lost), and moves its traffic and its heartbeat to bus B (bus_switched);
#  - each device misses the gateway's heartbeat on bus A for its toggle window (0x1016, 1 s,
#    configured by the gateway with 0x2F10), raises EMCY 0x8130 and toggles to bus B;
#  - the ticks the devices miss meanwhile are stepped with their last setpoints (the telemetry
#    of those ticks is stale); then the control loop goes on over bus B and the rate still damps;
#  - 40 s: bus A comes back; the run stays on bus B (nothing switches back by itself).
scenario: can_bus_loss
description: skeleton damping on redundant buses; bus A dies, the gateway and the devices switch to bus B
spacecraft: ../../spacecraft/two_wheel_skeleton.yaml
duration_s: 60
can: {redundant: true, nominal: A}
time:
  mode: lockstep
  physics_rate_hz: 1000
  control_rate_hz: 10
initial_state:
  q_BN: [1, 0, 0, 0]
  omega_BN_B_deg_s: [0.6017, -0.5014, 0.6217]   # |omega| = 1 deg/s
  wheel_momentum_Nms: [0.6, 0.8]                # |h| = 1 N m s
adcs:
  law: two_wheel_damping
  damping_gain_Nms_per_rad: [3.0, 3.0]
nodes:
  - {name: dynamics, type: dynamics}
  - {name: sensors, type: sensors}
  - {name: adcs, type: adcs}
  - name: can-gateway
    type: can-gateway
    params:
      devices:
        - {wheel: rw_x, node_id: 0x11}
        - {wheel: rw_y, node_id: 0x12}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
faults:
  - {name: bus_a_dies, target: bus_a, kind: can_bus_loss, at_s: 20, until_s: 40}
criteria:
  - {name: injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: switched_to_bus_b, metric: can_bus_switches, op: ">=", limit: 1}
  - {name: switched_only_once, metric: can_bus_switches, op: "<=", limit: 1}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: still_damps, metric: rate_reduction, op: ">=", limit: 2.9}   # 2.971 without the fault
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
