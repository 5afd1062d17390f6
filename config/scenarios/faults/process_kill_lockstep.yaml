# process_kill_restart.yaml in lockstep: rw_y's device driver SIGKILLed at 8 s and the flight
# software at 18 s, both restarted 0.5 s (wall) after they died. Sim time stands still while
# the driver is missing (the plant waits for its wheel's effect of the tick); the restarted
# driver reads the newest SimClock tick, answers the plant for it as a SYNC it missed while
# down, then takes its tick numbering from the SYNC counter (nodes/common/canopen_device.cpp),
# the gateway configures and starts it again, and the run goes on as if nothing had happened
# to the physics. Detection latencies are 0 in sim time here: see the fault table's
# detection_latency_wall_s for the wall time.
scenario: process_kill_lockstep
description: skeleton damping in lockstep, rw_y's driver and then the flight software SIGKILLed and restarted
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
  - {name: adcs, type: adcs, restart: {policy: on_failure, max_restarts: 2, delay_s: 0.5}}
  - name: can-gateway
    type: can-gateway
    params:
      devices:
        - {wheel: rw_x, node_id: 0x11}
        - {wheel: rw_y, node_id: 0x12}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - name: rw-y
    type: rw-driver
    params: {wheel: rw_y, node_id: 0x12}
    restart: {policy: on_failure, max_restarts: 2, delay_s: 0.5}
faults:
  - {name: rw_y_driver_killed, target: rw-y, kind: process_kill, at_s: 8}
  - {name: adcs_killed, target: adcs, kind: process_kill, at_s: 18}
criteria:
  - {name: both_injected, metric: faults_injected, op: ">=", limit: 2}
  - {name: both_detected, metric: faults_detected, op: ">=", limit: 2}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: both_restarted, metric: node_restarts, op: ">=", limit: 2}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  # The restarted flight software is handed its sensors' unacknowledged history first; it
  # commands only the tick the plant waits at, never a tick already sent (the gateway drops those).
  - {name: no_stale_commands, metric: stale_commands_dropped, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: wheels_take_up_body_loss, metric: momentum_transfer_error_rel, op: "<=", limit: 1.0e-6}
  - {name: rate_reduced, metric: rate_reduction, op: ">=", limit: 1.5}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
