# The six-jet fuel baseline's spacecraft (zhang_hao_six_jet.yaml) with its z jets made
# redundant: jet_pz_b and jet_mz_b give the same torques as jet_pz and jet_mz and sit on a
# second valve bank, behind its own latch valve. The six-jet selection fires a slot's first
# jet while the flight software lets it, else its twin (law_factory.cpp).
name: zhang_hao_six_jet_redundant_z
description: seed 001 six-jet spacecraft with redundant z jets on a second valve bank
body:
  mass_kg: 250.0
  com_B_m: [0, 0, 0]
  inertia_kg_m2:
    - [60.0,  0.5, -0.3]
    - [ 0.5, 55.0,  0.4]
    - [-0.3,  0.4, 50.0]
wheels:
  - name: rw_x
    axis_B: [1, 0, 0]
    inertia_kg_m2: 0.01
    max_torque_Nm: 0.1
    max_speed_rad_s: 628.0
  - name: rw_y
    axis_B: [0, 1, 0]
    inertia_kg_m2: 0.01
    max_torque_Nm: 0.1
    max_speed_rad_s: 628.0
thrusters:
  - {name: jet_px, torque_direction_B: [ 1, 0, 0], arm_m: 1.1, thrust_N: 0.25, min_on_time_s: 0.004, isp_s: 65.0}
  - {name: jet_py, torque_direction_B: [0,  1, 0], arm_m: 1.1, thrust_N: 0.25, min_on_time_s: 0.004, isp_s: 65.0}
  - {name: jet_pz, torque_direction_B: [0, 0,  1], arm_m: 1.1, thrust_N: 0.25, min_on_time_s: 0.004, isp_s: 65.0}
  - {name: jet_mx, torque_direction_B: [-1, 0, 0], arm_m: 1.1, thrust_N: 0.25, min_on_time_s: 0.004, isp_s: 65.0}
  - {name: jet_my, torque_direction_B: [0, -1, 0], arm_m: 1.1, thrust_N: 0.25, min_on_time_s: 0.004, isp_s: 65.0}
  - {name: jet_mz, torque_direction_B: [0, 0, -1], arm_m: 1.1, thrust_N: 0.25, min_on_time_s: 0.004, isp_s: 65.0}
  - {name: jet_pz_b, torque_direction_B: [0, 0,  1], arm_m: 1.1, thrust_N: 0.25, min_on_time_s: 0.004, isp_s: 65.0}
  - {name: jet_mz_b, torque_direction_B: [0, 0, -1], arm_m: 1.1, thrust_N: 0.25, min_on_time_s: 0.004, isp_s: 65.0}
