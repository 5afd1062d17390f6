# Seed 000's tracking run (PID + full feedforward, both antennas slewing 60 deg while the body
# holds zero attitude) with the X antenna's alpha encoder freezing at 20 s, in the middle of its
# slew (gimbal_encoder_glitch: the reading stays where it was; the drive cannot tell, so no
# EMCY comes). The flight software sees its command run away from the drive's frozen reading
# while the antenna encoder it tracks on still agrees with the command: the gimbal angle
# residual (commanded - measured by each, nodes/adcs/gimbal_fdir.hpp) passes 0.25 deg on the
# drive's encoder only, and three ticks later the drive's encoder is the fault, not the joint:
# gimbal_encoder_disagrees, and the antenna keeps tracking on its own encoder (no isolation).
# Measured: detected 0.16 s after the freeze; the X antenna tracks to 0.0005 deg as without it.
scenario: gimbal_encoder_glitch
description: seed 000 tracking with the X antenna's alpha encoder frozen mid-slew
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
  - {name: alpha_x_encoder_frozen, target: alpha_x, kind: gimbal_encoder_glitch, at_s: 20}
criteria:
  - {name: injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_within_0.5s, metric: fault_detection_latency_max_s, op: "<=", limit: 0.5}
  - {name: the_drive_encoder, metric: gimbal_encoder_faults, op: ">=", limit: 1}
  - {name: not_isolated, metric: gimbals_isolated, op: "<=", limit: 0}
  - {name: x_antenna_alpha_tracks_to_0.02deg, metric: max_error_deg_alpha_x, op: "<=", limit: 0.02}
  - {name: z_antenna_alpha_tracks_to_0.02deg, metric: max_error_deg_alpha_z, op: "<=", limit: 0.02}
  - {name: z_antenna_beta_tracks_to_0.02deg, metric: max_error_deg_beta_z, op: "<=", limit: 0.02}
  - {name: body_held_to_0.03deg, metric: max_attitude_error_deg, op: "<=", limit: 0.03}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
