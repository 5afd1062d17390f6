# A node cut off from the DDS domain in lockstep, on the walking-skeleton spacecraft damping its
# rate with two wheels: at 5 s `hil run` cuts the CAN gateway off for 3 s of wall time (kind
# dds_cutoff). No wheel command reaches the gateway, so no SYNC goes out and the whole stack
# waits: sim time stands still. Deadlines are not watched in lockstep (every stream would miss
# one at once); the gateway's liveliness is: its WheelTelemetry writer's lease (2 s) runs out
# (dds_liveliness_lost, stamped with the tick the cut landed on: sim time stood still; the
# launcher sends the cut from outside the tick loop, so on a loaded machine the stack may run a
# few ticks past at_s before it lands) and comes back when the cut is over (dds_liveliness_back). Then the run goes on where it stopped: the plant's trajectory is
# bit-identical to the same run without the fault (the suite compares the two truth.csv files).
# dds_cutoff.yaml cuts the sensors node off in real time.
scenario: dds_cutoff_lockstep
description: skeleton damping in lockstep, the CAN gateway cut off from the DDS domain for 3 s
spacecraft: ../../spacecraft/two_wheel_skeleton.yaml
duration_s: 30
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
  - {name: gateway_cut_off, target: can-gateway, kind: dds_cutoff, at_s: 5, params: {duration_s: 3}}
criteria:
  - {name: injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: liveliness_lost, metric: dds_liveliness_losses, op: ">=", limit: 1}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: rate_reduced, metric: rate_reduction, op: ">=", limit: 1.5}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
