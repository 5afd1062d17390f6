# Seed 000 (Gou & Li), section 3: the satellite with two 2-axis tracking antennas holds zero
# attitude in inertial space while both antennas slew (the Fig. 2 command: accelerate,
# constant rate, decelerate; the X antenna without the constant-rate segment), under the
# eq. (13) "dynamics-control integrated" law: PID plus feedforward from the paper's inertia
# model (eq. 10, D and U evaluated at the commanded angles, command rate and acceleration as
# estimates). The plant is exact (no small-angle simplification); body torque comes from three
# reaction wheels, gimbal torque from the gimbal motors, all behind CAN devices.
# The paper gives no numbers for Fig. 3 ("quite satisfactory"); the criteria ask for antenna
# pointing of the order required of a tracking antenna — 0.01 deg class, a tenth of a typical
# 0.1 deg pointing budget so that attitude knowledge and structure keep the rest — and a body
# held to 0.01 deg while 35 kg of antenna swing through 60 deg.
# Gains (eq. 13's K_p, K_i, K_d) by pole placement on the diagonal inertia: antennas at 3 rad/s,
# body at 0.6 rad/s. The paper's feedforward carries inertia x commanded acceleration only; the
# velocity-product coupling of the constant-rate segment is left to the PID, and at 0.3 rad/s
# the body error reached 0.013 deg there (measured), at 0.6 rad/s 0.0034 deg.
scenario: gou_li_tracking
description: seed 000 antenna tracking, PID + full feedforward
spacecraft: ../spacecraft/gou_li_three_body.yaml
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
criteria:
  - {name: antennas_track_to_0.01deg, metric: max_tracking_error_deg, op: "<=", limit: 0.01}
  - {name: body_held_to_0.01deg, metric: max_attitude_error_deg, op: "<=", limit: 0.01}
  - {name: bus_load_under_50pct, metric: can_bus_load_pct, op: "<", limit: 50}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
  - {name: no_false_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
