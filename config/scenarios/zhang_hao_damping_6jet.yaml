# The fuel baseline of seed 001, section 3: the same spacecraft and start as
# zhang_hao_damping.yaml, but with six pure-torque jets (+-x, +-y, +-z) removing the momentum
# directly, wheels idle. The fuel-optimal selection (eqs. 1-15) then fires up to three jets and
# needs the L1 norm ||p||_1 of the body-frame momentum in on-time x torque, against ||p||_2 for
# the single jet after the wheels turn it onto -H. Paper: 1.97 N m s against 1.33 (48.1 % more).
scenario: zhang_hao_damping_6jet
description: seed 001 six-jet direct momentum removal (fuel baseline)
spacecraft: ../spacecraft/zhang_hao_six_jet.yaml
duration_s: 120
time: {mode: lockstep, physics_rate_hz: 1000, control_rate_hz: 10}
initial_state:
  omega_BN_B_deg_s: [0, 0, 1]
  wheel_momentum_Nms: [0.6, 0.8]
adcs:
  law: zhang_hao
  sequence: six_jet
  damping_gain_Nms_per_rad: [6.0, 6.0]
  stop_momentum_Nms: 6.0e-4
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
        - {thrusters: [jet_px, jet_py, jet_pz, jet_mx, jet_my, jet_mz], node_id: 0x21}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
  - name: valves
    type: thruster-driver
    params: {thrusters: [jet_px, jet_py, jet_pz, jet_mx, jet_my, jet_mz], node_id: 0x21}
criteria:
  - {name: momentum_removed, metric: residual_momentum_Nms, op: "<=", limit: 1.0e-3}
  - {name: conservation_up_to_jet_impulse, metric: momentum_drift_rel, op: "<=", limit: 1.0e-4}
  # delivered impulse equals the L1 bound within 2 %: checked as l1_bound_ratio below
  - {name: impulse_at_l1_bound, metric: jet_impulse_over_l1_bound, op: "<=", limit: 1.02}
  - {name: impulse_not_below_l1_bound, metric: jet_impulse_over_l1_bound, op: ">=", limit: 0.98}
  - {name: bus_load_under_50pct, metric: can_bus_load_pct, op: "<", limit: 50}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
  - {name: no_false_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
