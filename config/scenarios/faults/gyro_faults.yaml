# Gyro faults on the walking-skeleton spacecraft while it damps its rate with two wheels (the
# two_wheel_damping run, with a gyro of 2e-5 rad/s = 0.0011 deg/s white noise per axis):
# - 20-60 s: the x axis reads 0.05 deg/s more (bias step). The law damps what it measures, so
#   it drives the true x rate towards -0.05 deg/s until the bias goes.
# - 80-90 s: the gyro flags every sample invalid (dropout); the law commands zero torque
#   rather than act on no rate, and the body keeps its rate (momentum stays conserved).
# - 120-150 s: 0.05 deg/s of extra noise per axis; the law turns it into torque noise.
# The flight software's sensor monitor (nodes/adcs/sensor_monitor.hpp) compares the gyro with
# the rate the star tracker's consecutive attitudes imply (2 s window, 20 samples). Latencies
# follow from its logic (measured, lockstep: 0.5 s, 0.2 s, 0.9 s):
# - bias: the window's mean residual has to pass the 2e-4 rad/s floor; each biased sample adds
#   1/20 of the 8.7e-4 rad/s step, so the 6th does (ticks 200-205): 0.5 s.
# - dropout: three invalid samples in a row, the injection's tick being the first: 0.2 s.
# - noise: the median of the window's 20 residual differences rises once about half of them
#   are noisy, 10-12 samples: about 1 s. The limit, 1.5 s, is three quarters of the window.
# The damping suffers (40 s held at the bias, 10 s without a rate) but still brings 1 deg/s
# down more than 10x in 200 s (26x measured, 42x without faults).
scenario: gyro_faults
description: skeleton damping with a gyro bias step, a gyro dropout and a gyro noise rise
spacecraft: ../../spacecraft/two_wheel_skeleton.yaml
duration_s: 200
time:
  mode: lockstep
  physics_rate_hz: 1000
  control_rate_hz: 10
initial_state:
  q_BN: [1, 0, 0, 0]
  omega_BN_B_deg_s: [0.6017, -0.5014, 0.6217]   # |omega| = 1 deg/s
  wheel_momentum_Nms: [0.6, 0.8]                # |h| = 1 N m s
adcs:
  law: two_wheel_damping
  damping_gain_Nms_per_rad: [3.0, 3.0]
nodes:
  - {name: dynamics, type: dynamics}
  - {name: sensors, type: sensors, params: {gyro_noise_rad_s: 2.0e-5, seed: 7}}
  - {name: adcs, type: adcs}
  - name: can-gateway
    type: can-gateway
    params:
      devices:
        - {wheel: rw_x, node_id: 0x11}
        - {wheel: rw_y, node_id: 0x12}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
faults:
  - {name: gyro_x_bias, target: gyro, kind: gyro_bias_step, at_s: 20, until_s: 60, params: {axis: x, bias_deg_s: 0.05}}
  - {name: gyro_dropout, target: gyro, kind: gyro_dropout, at_s: 80, until_s: 90}
  - {name: gyro_noisy, target: gyro, kind: gyro_noise_rise, at_s: 120, until_s: 150, params: {sigma_deg_s: 0.05}}
criteria:
  - {name: all_injected, metric: faults_injected, op: ">=", limit: 3}
  - {name: all_detected, metric: faults_detected, op: ">=", limit: 3}
  - {name: detected_within_1_5s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.5}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: still_damped_10x, metric: rate_reduction, op: ">=", limit: 10}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
