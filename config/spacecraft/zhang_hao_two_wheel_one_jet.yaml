# The underactuated spacecraft of seed 001 (Zhang & Hao): two coplanar reaction wheels on the
# body x and y axes and a single jet "installed on the +y axis, producing a torque along -x"
# (section 3, Fig. 3). Used for the two-wheel rate damping (eqs. 16-23), the wheel-driven
# turn that points the jet's torque against the total momentum (eqs. 24-25) and the jet
# firing T_jet = -xi H (eq. 26).
#
# The paper gives no inertia, wheel or jet sizes. The ones below are chosen so that the
# paper's section 3 numbers are plausible:
# - Inertia of order 50 kg m^2 (a ~250 kg, 1.1 m bus: 250 (1.1^2 + 1.1^2) / 12 = 50), unequal
#   principal moments, small products of inertia. The paper starts at 1 deg/s with 1 N m s in
#   the wheels and removes 1.33 N m s in total: with J_zz = 50 kg m^2 a 1 deg/s spin about z
#   (the axis without a wheel) carries 50 x 0.01745 = 0.87 N m s, which with 1 N m s in the
#   x-y wheels gives |H| = sqrt(0.87^2 + 1^2) = 1.33 N m s. (An inertia of several hundred
#   kg m^2 would put 5 N m s or more in the body at 1 deg/s: the paper's 1.33 N m s would then
#   be impossible.) The origin O is the centre of mass (com_B_m = 0).
# - Wheels: 0.1 N m, rotor 0.01 kg m^2 at 6000 rpm (628 rad/s) = 6.3 N m s. Rate damping moves
#   the body's 0.87 N m s into wheels already holding 1 N m s: at most ~2.3 N m s, a third of
#   the capacity, and 0.1 N m damps 1 deg/s about x or y in about 10 s.
# - Jet: one cold-gas nozzle (N2, Isp 65 s) of 0.5 N on the +y face, 0.55 m from the centre of
#   mass, firing along -z: torque r x F = (0, 0.55, 0) x (0, 0, -0.5) = (-0.275, 0, 0) N m, i.e.
#   along -x as the paper requires (checked by a test). Removing 1.33 N m s takes 4.8 s of
#   on-time and 3.8 g of gas. The 4 ms minimum on-time gives a minimum angular-impulse bit of
#   0.275 x 0.004 = 1.1e-3 N m s, the size of the paper's residual total momentum (Fig. 6,
#   about 1e-3 N m s). The jet's force also accelerates the centre of mass (0.5 N on 250 kg,
#   2 mm/s per second of firing): the multibody plant carries that translation; the torque
#   about the centre of mass is the r x F above.
name: zhang_hao_two_wheel_one_jet
description: two coplanar reaction wheels (x, y) and one jet on +y giving torque along -x (seed 001)
body:
  mass_kg: 250.0
  com_B_m: [0, 0, 0]
  inertia_kg_m2:        # about the centre of mass, rotors included, body axes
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
  - name: jet_y
    position_B_m: [0, 0.55, 0]   # on the +y axis
    direction_B: [0, 0, -1]      # force on the spacecraft; torque (-0.275, 0, 0) N m
    thrust_N: 0.5
    min_on_time_s: 0.004
    isp_s: 65.0
