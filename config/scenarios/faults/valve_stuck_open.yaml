# Fault injection on seed 001's single jet: its valve sticks open for 2 s while the flight
# software is removing momentum with it (jet firing starts at about 1276 s). The valve's
# electronics see more flow than commanded and raise EMCY 0x5000; the gateway reports the
# detection. The jet's extra impulse is removed again by the same jet once the valve is freed
# (there is one jet: isolating it is not an option here).
scenario: valve_stuck_open
description: seed 001 damping with the jet's valve stuck open for 2 s during jet firing
spacecraft: ../../spacecraft/zhang_hao_two_wheel_one_jet.yaml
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
faults:
  - {name: jet_stuck_open, target: jet_y, kind: valve_stuck_open, at_s: 1290, until_s: 1292}
criteria:
  - {name: fault_injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: fault_detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: damped_anyway, metric: final_rate_rad_s, op: "<=", limit: 4.0e-5}
  - {name: bus_load_under_50pct, metric: can_bus_load_pct, op: "<", limit: 50}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
