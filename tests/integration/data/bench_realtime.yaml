# The walking skeleton in real time at 10x for 80 s of sim (8 s wall): a bench that stays up long
# enough for command-line tools and device faults against it.
scenario: bench_realtime
description: walking skeleton in real time, for tools against a running bench
spacecraft: ../../../config/spacecraft/two_wheel_skeleton.yaml
duration_s: 80
time: {mode: realtime, time_scale: 10, physics_rate_hz: 1000, control_rate_hz: 10, rt_priority: 80, rt_cpu: 0}
initial_state:
  omega_BN_B_deg_s: [0.6017, -0.5014, 0.6217]
  wheel_momentum_Nms: [0.6, 0.8]
adcs: {law: two_wheel_damping, damping_gain_Nms_per_rad: [3.0, 3.0]}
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
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
