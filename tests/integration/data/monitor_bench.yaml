# The walking-skeleton damping in real time at 1x for 25 s: a bench for `hil monitor` to look
# at while it runs (tests/integration/test_monitor.cpp).
scenario: monitor_bench
description: walking skeleton in real time, watched by hil monitor
spacecraft: ../../../config/spacecraft/two_wheel_skeleton.yaml
duration_s: 25
time: {mode: realtime, time_scale: 1, physics_rate_hz: 1000, control_rate_hz: 10}
initial_state:
  omega_BN_B_deg_s: [0.6017, -0.5014, 0.6217]
  wheel_momentum_Nms: [0.6, 0.8]
# A target for the live attitude error (TruthState.attitude_error_rad): N itself. The damping law
# does not steer to it, so the error grows as the craft turns; it is there to be watched.
adcs: {law: two_wheel_damping, damping_gain_Nms_per_rad: [3.0, 3.0], target_q_BN: [1, 0, 0, 0]}
nodes:
  - {name: dynamics, type: dynamics}
  - {name: sensors, type: sensors}
  - {name: adcs, type: adcs}
  - name: can-gateway
    type: can-gateway
    params: {devices: [{wheel: rw_x, node_id: 0x11}, {wheel: rw_y, node_id: 0x12}]}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
criteria:
  - {name: rate_falling, metric: rate_reduction, op: ">=", limit: 1.3}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
