# Seed 001 (Zhang & Hao), section 3: an underactuated spacecraft — two coplanar wheels (x, y)
# and one jet on +y giving torque along -x — removes all its angular momentum with the wheels
# and the single jet: two-wheel damping (eq. 16), turning the jet's torque against the total
# momentum with the wheels (eqs. 24-25), firing T_jet = -xi H (eq. 26) as PWM on-times quantised
# to the valve's minimum on-time, repeated until |H| is at the level of one impulse bit.
# Start as in the paper: 1 deg/s body rate, wheels holding 1 N m s.
# Paper: damping accuracy about 4.0e-5 rad/s; total momentum falls stepwise to about 1e-3
# N m s; the system lost 1.33 N m s and the jet delivered 1.33 N m s (no waste).
scenario: zhang_hao_damping
description: seed 001 single-jet momentum removal (damping, jet alignment, jet firing)
spacecraft: ../spacecraft/zhang_hao_two_wheel_one_jet.yaml
duration_s: 2000
time: {mode: lockstep, physics_rate_hz: 1000, control_rate_hz: 10}
initial_state:
  omega_BN_B_deg_s: [0, 0, 1]        # 1 deg/s about z, the axis without a wheel
  wheel_momentum_Nms: [0.6, 0.8]     # 1 N m s in the wheels: |H| = 1.33 N m s in all
adcs:
  law: zhang_hao
  sequence: underactuated
  damping_gain_Nms_per_rad: [6.0, 6.0]
  jet_gain_per_s: 0.01
  stop_momentum_Nms: 6.0e-4          # above half the jet's 1.1e-3 N m s impulse bit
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
  - {name: damped, metric: final_rate_rad_s, op: "<=", limit: 4.0e-5}
  - {name: momentum_removed, metric: residual_momentum_Nms, op: "<=", limit: 1.0e-3}
  - {name: no_wasted_fuel, metric: jet_efficiency, op: ">=", limit: 0.99}
  - {name: conservation_up_to_jet_impulse, metric: momentum_drift_rel, op: "<=", limit: 1.0e-4}
  - {name: bus_load_under_50pct, metric: can_bus_load_pct, op: "<", limit: 50}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
  - {name: no_false_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
