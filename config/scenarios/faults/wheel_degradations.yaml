# The wheel faults short of a seizure, one after another on seed 001's four-wheel spacecraft
# (x, y, z and a skew wheel, the single jet), damping 1 deg/s about z with law fdir:
# - at 5 s rw_z's tachometer sticks (wheel_speed_stuck): the drive reports its rotor at the
#   last speed while the damping torques it hard;
# - at 10 s the skew wheel's motor loses 70 % of its torque (wheel_torque_loss, available
#   0.3): the drive still reports the torque it was asked for, the rotor does not follow;
# - at 18 s rw_x's bearing friction rises 50 times (wheel_friction_rise: 0.015 N m of drag on
#   a rotor holding 0.6 N m s).
# None of them raises an EMCY: the flight software's bearing residual (commanded torque
# against the momentum the tachometer shows) finds each and isolates the wheel. After the skew
# wheel the coplanar pair is left and the law switches to the paper's underactuated sequence;
# after rw_x nothing that can damp is left, and it goes to safe mode.
# Measured: isolated 0.2 s (stuck tachometer), 0.5 s (torque loss) and 0.4 s (friction) after
# the faults, three 10 Hz reports past the residual's threshold each.
# A stuck tachometer shows only while the wheel is torqued: on rw_x at 20 s (the pair's damping
# asking it for less than the residual's 0.01 N m) it went unnoticed.
scenario: wheel_degradations
description: torque loss, friction rise and a stuck tachometer on the four-wheel spacecraft, down to safe mode
spacecraft: ../../spacecraft/zhang_hao_four_wheel_one_jet.yaml
duration_s: 40
time: {mode: lockstep, physics_rate_hz: 1000, control_rate_hz: 10}
initial_state:
  omega_BN_B_deg_s: [0, 0, 1]
  wheel_momentum_Nms: [0.6, 0.8, 0, 0]
adcs:
  law: fdir
  underactuated_wheels: [rw_x, rw_y]
  damping_gain_Nms_per_rad: [6.0, 6.0, 6.0, 6.0]
  jet_gain_per_s: 0.01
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
        - {wheel: rw_z, node_id: 0x13}
        - {wheel: rw_s, node_id: 0x14}
        - {thrusters: [jet_y], node_id: 0x21}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
  - {name: rw-z, type: rw-driver, params: {wheel: rw_z, node_id: 0x13}}
  - {name: rw-s, type: rw-driver, params: {wheel: rw_s, node_id: 0x14}}
  - {name: valves, type: thruster-driver, params: {thrusters: [jet_y], node_id: 0x21}}
faults:
  - {name: rw_z_tach_stuck, target: rw_z, kind: wheel_speed_stuck, at_s: 5}
  - {name: rw_s_torque_loss, target: rw_s, kind: wheel_torque_loss, at_s: 10, params: {available: 0.3}}
  - {name: rw_x_friction, target: rw_x, kind: wheel_friction_rise, at_s: 18, params: {factor: 50}}
criteria:
  - {name: all_injected, metric: faults_injected, op: ">=", limit: 3}
  - {name: all_detected, metric: faults_detected, op: ">=", limit: 3}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: all_isolated, metric: wheels_isolated, op: ">=", limit: 3}
  - {name: in_safe_mode, metric: safe_mode, op: ">=", limit: 1}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
