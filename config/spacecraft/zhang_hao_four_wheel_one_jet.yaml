# Seed 001's spacecraft before its failures: the same body and single jet as
# zhang_hao_two_wheel_one_jet.yaml (the paper's underactuated spacecraft), with the full wheel
# set it started its life with: three orthogonal wheels plus a skewed fourth (a "3+1"
# configuration: the skew wheel can stand in for any one of the three). The paper's two
# coplanar wheels are rw_x and rw_y; losing rw_z and rw_s leaves exactly its spacecraft.
#
# Inertia: as in the two-wheel file, about the centre of mass with every rotor included (the
# two extra rotors add 0.01 kg m^2 each along their axes, far below the numbers' precision).
# All wheels are the same 0.1 N m, 0.01 kg m^2, 6000 rpm units.
name: zhang_hao_four_wheel_one_jet
description: four reaction wheels (x, y, z and a skew 3+1) and one jet on +y giving torque along -x (seed 001 before its failures)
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
  - name: rw_z
    axis_B: [0, 0, 1]
    inertia_kg_m2: 0.01
    max_torque_Nm: 0.1
    max_speed_rad_s: 628.0
  - name: rw_s
    axis_B: [0.57735026919, 0.57735026919, 0.57735026919]   # (1, 1, 1) / sqrt(3)
    inertia_kg_m2: 0.01
    max_torque_Nm: 0.1
    max_speed_rad_s: 628.0
thrusters:
  - name: jet_y
    position_B_m: [0, 0.55, 0]
    direction_B: [0, 0, -1]
    thrust_N: 0.5
    min_on_time_s: 0.004
    isp_s: 65.0
