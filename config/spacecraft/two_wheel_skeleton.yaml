# A small spacecraft with two reaction wheels on its x and y axes: the configuration of seed 001
# (Zhang & Hao) after the loss of its z wheel, used by the walking-skeleton damping scenario.
# The paper gives no sizes; these are chosen for a ~200 kg class microsatellite:
# - inertia of order 100 kg m^2 with unequal principal moments and small products of inertia
#   (a realistic body is never perfectly diagonal; the products couple the axes),
# - wheels of the 0.1 N m / 12 N m s class (rotor 0.02 kg m^2 at 6000 rpm = 628 rad/s gives
#   12.6 N m s), comfortably above the ~2 N m s the scenario must absorb.
name: two_wheel_skeleton
description: rigid body with two coplanar reaction wheels (x, y)
body:
  mass_kg: 200.0
  inertia_kg_m2:        # total, rotors included, about the centre of mass, body axes
    - [120.0,   1.2,  -0.8]
    - [  1.2, 100.0,   0.9]
    - [ -0.8,   0.9,  80.0]
wheels:
  - name: rw_x
    axis_B: [1, 0, 0]
    inertia_kg_m2: 0.02
    max_torque_Nm: 0.1
    max_speed_rad_s: 628.0
  - name: rw_y
    axis_B: [0, 1, 0]
    inertia_kg_m2: 0.02
    max_torque_Nm: 0.1
    max_speed_rad_s: 628.0
