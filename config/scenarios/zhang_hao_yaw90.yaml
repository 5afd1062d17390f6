# Seed 001, section 2 and 3: a damped (zero-momentum) underactuated spacecraft with only its
# two coplanar wheels turns 90 deg about z — the axis with no wheel — by two successive
# rotations about axes in the wheels' plane (eqs. 27-31), the smaller rotation first.
# Paper: rate accuracy 0.1 deg/s, final attitude error under 1 deg, some chatter as the
# rotation axis switches.
scenario: zhang_hao_yaw90
description: seed 001 full-attitude maneuver, 90 deg yaw with two wheels
spacecraft: ../spacecraft/zhang_hao_two_wheel_one_jet.yaml
duration_s: 700
time: {mode: lockstep, physics_rate_hz: 1000, control_rate_hz: 10}
initial_state:
  q_BN: [1, 0, 0, 0]
  omega_BN_B_deg_s: [0, 0, 0]
  wheel_momentum_Nms: [0, 0]
adcs:
  law: zhang_hao
  sequence: maneuver
  target_q_BN: [0.7071067811865476, 0, 0, 0.7071067811865476]   # 90 deg about z
  damping_gain_Nms_per_rad: [6.0, 6.0]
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
        - {thrusters: [jet_y], node_id: 0x21}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
  - {name: valves, type: thruster-driver, params: {thrusters: [jet_y], node_id: 0x21}}
criteria:
  - {name: attitude_within_1deg, metric: final_attitude_error_deg, op: "<", limit: 1.0}
  - {name: rate_within_0.1deg_s, metric: final_rate_deg_s, op: "<", limit: 0.1}
  - {name: settled, metric: settle_time_s, op: "<", limit: 700}
  - {name: bus_load_under_50pct, metric: can_bus_load_pct, op: "<", limit: 50}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
  - {name: no_false_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
