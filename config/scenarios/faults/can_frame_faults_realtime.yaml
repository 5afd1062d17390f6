# Lost and late CAN frames in real time, where no SYNC waits for an answer and a synchronous
# TPDO does not say which SYNC it answers (the gateway counts: the n-th complete set answers the
# n-th SYNC). The walking-skeleton spacecraft damps its rate with two wheels at 10 Hz:
#  - 8..10 s: 20 % of rw_x's TPDO1 (0x191, speed and torque) lost. Every lost set makes the
#    count lag the SYNCs by one; three sets in a row that each complete one SYNC after the one
#    they answer by count, promptly after the newer SYNC (within 10 ms), are a lost set
#    (answer_lateness.hpp, ShiftJudge): the count moves on, the skipped tick goes out stale,
#    telemetry_lost;
#  - 16..19 s: rw_x's TPDO1 70 ms late (less than the 100 ms period): every set still answers
#    its own SYNC, 70 ms behind rw_y's; the third in a row makes telemetry_late;
#  - 24..26 s: rw_x's TPDO1 150 ms late, longer than the period. Each set then completes after
#    the next SYNC, but 50 ms after it, not promptly as an answer to it would: still counted for
#    its own SYNC, 150 ms behind rw_y's, telemetry_late. (A delay of a whole period plus a few
#    ms could not be told from a lost set; CiA 301's synchronous window, 0x1007, draws the
#    same line.)
# The frames hit are the same on every run; when, in wall time, is not.
scenario: can_frame_faults_realtime
description: skeleton damping in real time with lost and late CAN frames
spacecraft: ../../spacecraft/two_wheel_skeleton.yaml
duration_s: 30
time:
  mode: realtime
  time_scale: 1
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
  - {name: rw_x_tpdo_lost, target: rw_x, kind: can_frame_drop, at_s: 8, until_s: 10,
     params: {fraction: 0.2, ids: [0x191], direction: rx}}
  - {name: rw_x_tpdo_late, target: rw_x, kind: can_frame_delay, at_s: 16, until_s: 19,
     params: {delay_ms: 70, ids: [0x191], direction: rx}}
  - {name: rw_x_tpdo_very_late, target: rw_x, kind: can_frame_delay, at_s: 24, until_s: 26,
     params: {delay_ms: 150, ids: [0x191], direction: rx}}
criteria:
  - {name: all_injected, metric: faults_injected, op: ">=", limit: 3}
  - {name: all_detected, metric: faults_detected, op: ">=", limit: 3}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
