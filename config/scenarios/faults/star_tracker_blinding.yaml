# Seed 000 antenna tracking (gou_li_tracking.yaml: PID + full feedforward, the body holding zero
# attitude while both antennas slew 60 deg) with the star tracker blinded for 2 s at 25 s,
# while the X antenna decelerates at 0.2 deg/s^2. The gou_li law needs the attitude: without a
# valid one it commands nothing for the tick (zero wheel and gimbal torques; its PID states are
# not advanced), so for 2 s the body floats and the antennas coast at their rate. The X
# antenna, commanded to slow down, runs 0.5 x 0.2 deg/s^2 x (2 s)^2 = 0.4 deg ahead
# (0.44 deg measured, 0.001 deg without the fault) and the body, pushed by the antennas'
# reaction, drifts to 0.0104 deg (0.0033 deg without the fault); the PID takes both back once
# the tracker sees again. The limits: the coast's 0.4 deg plus a quarter, twice the drift.
# Detection: the flight software's sensor monitor reports attitude_invalid at the third invalid
# sample in a row, the injection's tick being the first: 2 ticks of 20 ms = 0.04 s (measured);
# the limit allows one tick more. attitude_ok follows after 10 valid samples (0.18 s).
scenario: star_tracker_blinding
description: seed 000 antenna tracking with the star tracker blinded for 2 s mid-slew
spacecraft: ../../spacecraft/gou_li_three_body.yaml
duration_s: 70
time: {mode: lockstep, physics_rate_hz: 1000, control_rate_hz: 50}
adcs:
  law: gou_li
  feedforward: full
  feedforward_model: simplified
  body_bandwidth_rad_s: 0.6
  antenna_bandwidth_rad_s: 3.0
  # The Fig. 2 command (the paper prints no amplitudes: 60 deg at 2 deg/s, 0.2 deg/s^2 chosen).
  # Z antenna: accelerate 10 s, cruise 20 s, decelerate 10 s; X antenna: the same without the
  # constant-rate segment. The body holds zero attitude (unlisted DOFs hold 0).
  command:
    - {dof: alpha_z, start_time_s: 10, total_angle_deg: 60, max_rate_deg_s: 2, accel_deg_s2: 0.2}
    - {dof: beta_z, start_time_s: 10, total_angle_deg: 60, max_rate_deg_s: 2, accel_deg_s2: 0.2}
    - {dof: alpha_x, start_time_s: 10, total_angle_deg: 60, max_rate_deg_s: 2, accel_deg_s2: 0.2, shape: without_cruise}
    - {dof: beta_x, start_time_s: 10, total_angle_deg: 60, max_rate_deg_s: 2, accel_deg_s2: 0.2, shape: without_cruise}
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
        - {joints: [alpha_x, beta_x], node_id: 0x31}
        - {joints: [alpha_z, beta_z], node_id: 0x32}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
  - {name: rw-z, type: rw-driver, params: {wheel: rw_z, node_id: 0x13}}
  - {name: gimbal-x, type: gimbal-driver, params: {joints: [alpha_x, beta_x], node_id: 0x31}}
  - {name: gimbal-z, type: gimbal-driver, params: {joints: [alpha_z, beta_z], node_id: 0x32}}
faults:
  - {name: st_blinded, target: star_tracker, kind: star_tracker_blinding, at_s: 25, until_s: 27}
criteria:
  - {name: fault_injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: fault_detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_within_3_ticks, metric: fault_detection_latency_max_s, op: "<=", limit: 0.06}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: antennas_within_0.5deg, metric: max_tracking_error_deg, op: "<=", limit: 0.5}
  - {name: body_within_0.02deg, metric: max_attitude_error_deg, op: "<=", limit: 0.02}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
