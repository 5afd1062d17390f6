# CAN bus-off and a babbling node on the walking-skeleton spacecraft while it damps its rate:
#  - 20 s: rw_y's CAN controller goes bus-off for 300 ms of wall time (the device runtime's test
#    hook 0x2FF0; the minimum is 128 x 11 bits, 1.408 ms at 1 Mbit/s). Silent, it misses its
#    answers (telemetry_lost one window after the SYNC); on recovery it sends EMCY 0x8140
#    "recovered from bus-off" (emcy) and carries on, still operational;
#  - 40..42 s: a babbling node floods id 0x001 (above NMT, the bus's highest priority after it)
#    at 2 kHz; the gateway hears frames on ids no node sends (babbling). The userspace bus only
#    accounts the wire by default, so the flood costs load, not the other frames' arbitration.
scenario: can_bus_off
description: skeleton damping with a wheel's controller bus-off and a babbling node
spacecraft: ../../spacecraft/two_wheel_skeleton.yaml
duration_s: 60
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
  - {name: rw_y_bus_off, target: rw_y, kind: can_bus_off, at_s: 20, params: {recovery_ms: 300}}
  - {name: babbler, target: bus, kind: can_babbling, at_s: 40, until_s: 42, params: {id: 0x001, rate_hz: 2000}}
criteria:
  - {name: both_injected, metric: faults_injected, op: ">=", limit: 2}
  - {name: both_detected, metric: faults_detected, op: ">=", limit: 2}
  - {name: detected_within_2s, metric: fault_detection_latency_max_s, op: "<=", limit: 2.0}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
