# Hung processes in lockstep, on the walking-skeleton spacecraft damping its rate with two
# wheels: `hil run` stops rw_x's device driver (SIGSTOP) at 15 s for 1.5 s of wall time, then
# the sensors node at 30 s for 1 s, and lets each go on (SIGCONT).
# A stopped node stops sim time: every other node waits for its part of the tick. The gateway
# sees the driver silent (no answer to the SYNC within 100 ms: telemetry_lost; then
# heartbeat_lost after the 500 ms consumer time) and the flight software stops waiting for the
# wheel (wheel_lost); once it goes on, the driver answers the SYNC it held, its heartbeat comes
# back and so does the wheel. Nothing in the stack watches the sensors node: its hang is "not
# detected" in the fault table, and the run just resumes where it stood.
# In lockstep a hang costs wall time only: the physics is that of the run without it.
scenario: process_hang
description: skeleton damping with rw_x's driver and then the sensors node stopped for a while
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
  - {name: rw_x_driver_hangs, target: rw-x, kind: process_hang, at_s: 15, params: {duration_s: 1.5}}
  - {name: sensors_hang, target: sensors, kind: process_hang, at_s: 30, params: {duration_s: 1.0}}
criteria:
  - {name: both_injected, metric: faults_injected, op: ">=", limit: 2}
  - {name: driver_hang_detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_at_once, metric: fault_detection_latency_max_s, op: "<=", limit: 0.2}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: wheels_take_up_body_loss, metric: momentum_transfer_error_rel, op: "<=", limit: 1.0e-6}
  - {name: rate_reduced, metric: rate_reduction, op: ">=", limit: 2.5}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
