# CAN frame faults on the walking-skeleton spacecraft while it damps its rate with two wheels,
# injected in the gateway's fault channel (bus/can/fault_channel.hpp):
#  - 20..23 s: 20 % of rw_x's TPDO1 (0x191, speed and torque) lost on their way to the gateway.
#    In lockstep the gateway gives a missing answer up 400 ms after its SYNC (the heartbeat is
#    fine, so the device is alive: one frame was lost), publishes the tick with the last values
#    flagged stale and reports telemetry_lost;
#    The flight software's wheel FDIR ignores the stale republications (no new measurement);
#  - 60..62 s: every torque command to rw_y (RPDO1, 0x212) sent with 4 payload bits flipped,
#    behind the CRC (a wire bit error would be caught by it): the drive applies what it decoded,
#    and the flight software's drive residual (the torque the wheel reports applying against the
#    one commanded) isolates rw_y. The law here (two-wheel damping) does not reconfigure.
#  - 35..38 s: every TPDO1 of rw_x delayed 150 ms on its way to the gateway (a congested
#    transceiver queue). In lockstep the gateway waits for the late set (its answer window is
#    400 ms), so each set still answers its own SYNC; three sets in a row more than 50 ms behind
#    rw_y's answers to the same SYNCs make telemetry_late on rw_x.
# The same frames are hit on every run (the rules' streams are seeded by the faults' names).
scenario: can_frame_faults
description: skeleton damping with lost, late and corrupted CAN frames
spacecraft: ../../spacecraft/two_wheel_skeleton.yaml
duration_s: 95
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
  - {name: rw_x_tpdo_lost, target: rw_x, kind: can_frame_drop, at_s: 20, until_s: 23,
     params: {fraction: 0.2, ids: [0x191], direction: rx}}
  - {name: rw_x_tpdo_late, target: rw_x, kind: can_frame_delay, at_s: 35, until_s: 38,
     params: {delay_ms: 150, ids: [0x191], direction: rx}}
  - {name: rw_y_cmd_corrupt, target: rw_y, kind: can_frame_corrupt, at_s: 60, until_s: 62,
     params: {bits: 4, ids: [0x212], direction: tx}}
criteria:
  - {name: all_injected, metric: faults_injected, op: ">=", limit: 3}
  - {name: all_detected, metric: faults_detected, op: ">=", limit: 3}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
