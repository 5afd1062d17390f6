# The valve faults that deliver less than commanded, on seed 001's six-jet baseline removing its
# 1.33 N m s directly (the jets fire from the start; zhang_hao_damping_6jet.yaml), with the z
# jets redundant on a second valve bank (zhang_hao_six_jet_redundant_z.yaml):
# - at 0.5 s jet_mz, the jet removing the body's spin, sticks closed (valve_stuck_closed): the
#   valve bank reports no on-time for its commands. The flight software's on-time residual
#   ("less") isolates it, and the six-jet selection fires its twin jet_mz_b in its slot;
# - at 0.5 s jet_my's thrust drops to 30 % (valve_degraded): the bank reports the impulse it
#   delivered as on-time, less than commanded. No other bank has its torque: reported and kept,
#   and the closed-loop selection fires it longer.
# The momentum is removed all the same.
# Measured: EMCY 0x5000 of the bank 0.1 s after the faults; jet_mz's residual 0.2 s after (isolated,
# jet_mz_b fires in its slot), jet_my's 0.3 s after (kept); residual momentum 6.2e-4 N m s,
# delivered impulse 1.01 x the L1 bound.
scenario: valve_faults_six_jet
description: six-jet momentum removal with a jet stuck closed (its twin takes over) and a weak jet
spacecraft: ../../spacecraft/zhang_hao_six_jet_redundant_z.yaml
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
        - {thrusters: [jet_pz_b, jet_mz_b], node_id: 0x22}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
  - name: valves
    type: thruster-driver
    params: {thrusters: [jet_px, jet_py, jet_pz, jet_mx, jet_my, jet_mz], node_id: 0x21}
  - name: valves-b
    type: thruster-driver
    params: {thrusters: [jet_pz_b, jet_mz_b], node_id: 0x22}
faults:
  - {name: jet_mz_stuck_closed, target: jet_mz, kind: valve_stuck_closed, at_s: 0.5}
  - {name: jet_my_weak, target: jet_my, kind: valve_degraded, at_s: 0.5, params: {thrust: 0.3}}
criteria:
  - {name: both_injected, metric: faults_injected, op: ">=", limit: 2}
  - {name: both_detected, metric: faults_detected, op: ">=", limit: 2}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: stuck_jet_isolated, metric: jets_isolated, op: ">=", limit: 1}
  - {name: momentum_removed, metric: residual_momentum_Nms, op: "<=", limit: 1.0e-3}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
