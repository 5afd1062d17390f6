# The fuel baseline of seed 001 (Zhang & Hao, section 3): the same spacecraft as
# zhang_hao_two_wheel_one_jet.yaml, damped directly by six jets whose torques are along
# +x, +y, +z, -x, -y, -z ("the 6-jet combination"). The paper reports 1.97 N m s of jet angular
# impulse for this set against 1.33 N m s for the wheel-assisted single jet (48.1 % more).
#
# Each "jet" is a balanced pair of nozzles fired together (thruster form torque_direction_B +
# arm_m): no net force, a pure torque thrust_N x arm_m whatever the centre of mass. The pair is
# two 0.25 N nozzles 1.1 m apart (on opposite faces of the 1.1 m bus): 0.275 N m, the same
# torque and the same total thrust (hence the same gas flow, 2 x 0.25 N = 0.5 N) as the single
# jet, so on-time, angular impulse and propellant compare one to one with the single-jet
# scenario. Minimum on-time 4 ms as there (1.1e-3 N m s minimum angular-impulse bit).
# Mass, inertia and the two wheels are copied from zhang_hao_two_wheel_one_jet.yaml (see the
# reasoning there); keep the two files in step.
name: zhang_hao_six_jet
description: seed 001 spacecraft with six pure-torque jets (+-x, +-y, +-z), the fuel baseline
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
