# Seed 001's story told from before its failures. The spacecraft starts with four wheels
# (x, y, z and a skew wheel) and the single jet, spinning at 1 deg/s about z with 1 N m s in
# the x-y wheels, and damps its rate with eq. (16) on all four wheels. Then its wheels fail:
# - at 5 s the skew wheel's bearing seizes: the flight software's bearing residual (the
#   rotor's momentum stops following its motor torque) isolates it; three orthogonal wheels
#   are left and the three-axis damping goes on with them;
# - at 15 s rw_z seizes too: only the coplanar pair rw_x, rw_y is left, which is exactly the
#   paper's underactuated spacecraft, and the flight software switches to its sequence: two-
#   wheel damping (eq. 16), jet alignment (eqs. 24-25), jet firing (eq. 26), hold.
# The seized rotors give their momentum to the body (they now turn with it, and count in its
# inertia), so the jet has to remove all the momentum the spacecraft had; it must still damp
# to the paper's accuracy (4.0e-5 rad/s) with no fuel wasted.
# Detection latency: a seizing rotor loses its momentum within one tick (the wheel profile's
# seizure time constant is 0.02 s), then the seized bearing holds it against its motor torque;
# either way the bearing residual is far above 0.01 N m, and 3 consecutive reports of it isolate
# the wheel: 0.3 s after the seizure, as long as the damping still asks the wheel for more than
# 0.01 N m (it does at 5 s and 15 s; with the rate nearly damped it would not, and only the EMCY
# 0x7121 of the drive would tell).
scenario: wheel_failures_to_underactuated
description: four wheels fail down to seed 001's two coplanar wheels and one jet, and still damp
spacecraft: ../../spacecraft/zhang_hao_four_wheel_one_jet.yaml
duration_s: 2000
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
  - {name: rw_s_seizes, target: rw_s, kind: wheel_seized, at_s: 5}
  - {name: rw_z_seizes, target: rw_z, kind: wheel_seized, at_s: 15}
criteria:
  - {name: both_injected, metric: faults_injected, op: ">=", limit: 2}
  - {name: both_detected, metric: faults_detected, op: ">=", limit: 2}
  - {name: detected_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: both_isolated, metric: wheels_isolated, op: ">=", limit: 2}
  - {name: not_in_safe_mode, metric: safe_mode, op: "<=", limit: 0}
  - {name: damped, metric: final_rate_rad_s, op: "<=", limit: 4.0e-5}
  - {name: momentum_removed, metric: residual_momentum_Nms, op: "<=", limit: 1.0e-3}
  - {name: no_wasted_fuel, metric: jet_efficiency, op: ">=", limit: 0.99}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
