# gimbal_jammed again, but the drive does not notice its jam (fault param silent: a drive
# without stall monitoring, or a jam past its output sensing): no EMCY 0x5000, no fault bit,
# the drive still reports ready. Only the flight software's gimbal angle residual can tell
# (nodes/adcs/gimbal_fdir.hpp): the drive's encoder stops following the commanded slew and so
# does the antenna's own encoder, three 50 Hz ticks in a row past 0.25 deg: not_following, and
# the X gimbal is isolated as on the EMCY (both its axes held, the antenna stops tracking),
# while the body keeps its attitude and the Z antenna keeps tracking. Against the EMCY the
# residual is slower (the slew must first run 0.25 deg away from the jam) and the jammed axis
# is driven meanwhile.
# Measured: gimbal_angle_residual 0.24 s after the jam (EMCY: 0.02 s), isolation at that tick;
# body 0.019 deg, Z antenna beta 0.013 deg, alpha 0.001 deg: the same limits as gimbal_jammed.
scenario: gimbal_jammed_silent
description: seed 000 tracking with the X antenna's alpha gimbal jammed mid-slew, unnoticed by its drive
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
  - {name: alpha_x_jams_silently, target: alpha_x, kind: gimbal_jammed, at_s: 20, params: {silent: 1}}
criteria:
  - {name: injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: detected_within_0.5s, metric: fault_detection_latency_max_s, op: "<=", limit: 0.5}
  - {name: gimbal_isolated, metric: gimbals_isolated, op: ">=", limit: 1}
  - {name: isolated_on_the_residual, metric: gimbal_residual_isolations, op: ">=", limit: 1}
  - {name: z_antenna_alpha_tracks_to_0.02deg, metric: max_error_deg_alpha_z, op: "<=", limit: 0.02}
  - {name: z_antenna_beta_tracks_to_0.02deg, metric: max_error_deg_beta_z, op: "<=", limit: 0.02}
  - {name: body_held_to_0.03deg, metric: max_attitude_error_deg, op: "<=", limit: 0.03}
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
