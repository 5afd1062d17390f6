# Error frames on the walking-skeleton spacecraft while it damps its rate: from 20 s to 30 s half
# of rw_y's transmissions are corrupted on the wire (a disturbed transceiver; the device
# runtime's test hook 0x2FF1). Each is destroyed by an error frame and retried by its controller,
# and the node's fault confinement (ISO 11898-1) runs: its transmit error counter rises by 8 per
# error and falls by 1 per frame that gets through, so it climbs by about 3.5 a frame:
#  - past 127 the node is error passive and says so: EMCY 0x8120 (emcy);
#  - past 255 it goes bus-off for the minimum recovery (128 x 11 bits), the frame it was sending
#    is lost, and on recovery it sends EMCY 0x8140 and starts again at 0;
#  - at 30 s the transceiver is healthy again; the counter falls back and EMCY 0x8120 is reset.
scenario: can_error_frames
description: skeleton damping while a wheel's transmissions are hit by error frames (error passive, bus-off)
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
  - {name: rw_y_error_frames, target: rw_y, kind: can_error_frames, at_s: 20, until_s: 30, params: {fraction: 0.5}}
criteria:
  - {name: injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_within_5s, metric: fault_detection_latency_max_s, op: "<=", limit: 5.0}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
