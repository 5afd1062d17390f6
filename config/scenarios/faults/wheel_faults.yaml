# Wheel faults on the walking-skeleton spacecraft while it damps its rate with two wheels:
# rw_y's bearing seizes at 20 s (its drive sees the stall and raises EMCY 0x7121 "motor
# blocked"); rw_x loses power at 60 s for one second of wall time (silent: its heartbeat is
# missed, the flight software stops waiting for it; it boots again, the gateway configures and
# starts it, and it rejoins). The total momentum stays conserved through both.
# Detection: the power cut one tick later (no answer to the SYNC); the seizure by the flight
# software's bearing residual 0.3 s later (the rotor stops following its motor torque: three
# reports), and by the drive's own stall EMCY 0x7121 when it has seen a demand above 0.01 N m
# with the rotor still for 100 ms, which the damping law's falling demand reaches only seconds
# later (4.8 s here). The law here (two-wheel damping) does not reconfigure on the isolation;
# wheel_failures_to_underactuated.yaml shows the law that does.
scenario: wheel_faults
description: skeleton damping with a seized wheel and a wheel power cycle
spacecraft: ../../spacecraft/two_wheel_skeleton.yaml
duration_s: 200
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
  - {name: rw_y_seizes, target: rw_y, kind: wheel_seized, at_s: 20}
  - {name: rw_x_power_cut, target: rw_x, kind: device_power_off, at_s: 60, params: {duration_ms: 1000}}
criteria:
  - {name: both_injected, metric: faults_injected, op: ">=", limit: 2}
  - {name: both_detected, metric: faults_detected, op: ">=", limit: 2}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
