# Seed 001's underactuated damping with a redundant jet: the prime jet's valve starts leaking
# (a quarter of the nominal flow through the closed poppet) at 300 s, while the wheels are still
# damping and no jet is commanded.
# - Detection: the valve electronics raise EMCY 0x5000 (more than commanded: the gateway's
#   detection) and the flight software's on-time residual sees 0.025 s per period of uncommanded
#   on-time (0.075 s over its three-period window, above its 0.05 s floor).
# - Isolation: the prime bank's latch valve is shut (ThrusterCommand isolate_mask -> SDO 0x2201 = 0),
#   which stops the leak; the redundant jet on bank B does the jet firing later in the sequence.
# A leak below about 17 % of the flow stays under the residual's floor (the EMCY still reports
# it): the flight software does not isolate a jet for it.
scenario: valve_leak
description: seed 001 damping, the prime jet's valve leaking from 300 s; latch shut, redundant jet takes over
spacecraft: ../../spacecraft/zhang_hao_two_wheel_two_jet.yaml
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
        - {thrusters: [jet_y_b], node_id: 0x22}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
  - {name: valves-a, type: thruster-driver, params: {thrusters: [jet_y], node_id: 0x21}}
  - {name: valves-b, type: thruster-driver, params: {thrusters: [jet_y_b], node_id: 0x22}}
faults:
  - {name: jet_leaks, target: jet_y, kind: valve_leak, at_s: 300, params: {flow: 0.25}}
criteria:
  - {name: fault_injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: fault_detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: latch_shut, metric: latches_shut, op: ">=", limit: 1}
  - {name: prime_jet_isolated, metric: jets_isolated, op: ">=", limit: 1}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: damped_anyway, metric: final_rate_rad_s, op: "<=", limit: 4.0e-5}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
