# The three-rigid-body, seven-degree-of-freedom satellite of seed 000 (Gou & Li): a central body
# epsilon_c carrying two tracking antennas with two gimbal axes each. Mass properties and mount
# positions are the paper's section 3 values, exactly (mm converted to m).
#
# Frames (section 1, text after Fig. 1):
# - B = epsilon_c, origin O: "a fixed reference point of epsilon_c, generally chosen as the
#   system centre of mass with every appendage at its nominal position". With the section 3
#   numbers the system centre of mass at zero gimbal angles is at (-35.2, 0.2, 0.8) mm from O,
#   so O is near, not at, it; everything below is measured from O in B, as the paper states
#   ("the quantities tied to a frame are expressed in epsilon_c").
# - Mount (gimbal) frames: epsilon_ax^0 has its z axis parallel to OX and its x axis parallel
#   to OY (so its y axis is OZ): mount_dcm_PM has the columns (Y_B, Z_B, X_B). epsilon_az^0 is
#   parallel to B. An antenna frame coincides with its mount frame at zero angles.
# - Gimbal order: epsilon_ax^0 reaches epsilon_ax by 2(beta_x) then 1(alpha_x); epsilon_az^0
#   reaches epsilon_az by 1(alpha_z) then 2(beta_z). Positive rotations are right-handed
#   rotations of the frame, which is what the paper's joint-rate maps confirm:
#   S_x = [[1, 0], [0, cos alpha_x], [0, -sin alpha_x]] maps (alpha_x', beta_x') to the
#   antenna rate in epsilon_ax, i.e. omega = beta_x' y_M + alpha_x' x_A with
#   y_M = (0, cos alpha_x, -sin alpha_x) in A; likewise S_z = [[cos beta_z, 0], [0, 1],
#   [sin beta_z, 0]]. Joints are listed parent to child, so the joint order here is
#   (beta_x, alpha_x, alpha_z, beta_z) while the paper's Theta_x = {alpha_x, beta_x}.
# - Antenna centres of mass (11.7, 3.1, 140) mm: 140 mm along the antenna's z, i.e. outward
#   along +X_B for the X antenna and +Z_B for the Z antenna at zero angles.
#
# Reading of the printed values:
# - I_c prints "154, 1" for the (2,2) element: read 154.1.
# - I_c and the antenna inertias are taken about each body's own centre of mass (the paper
#   gives them next to the centre-of-mass positions; eq. (3) then moves them to O by the
#   parallel-axis theorem).
# - The mounts are as printed: both at x = 800.4 mm, the X antenna at z = -946.0 mm and the Z
#   antenna at z = +934.0 mm.
#
# Additions the paper does not have (it assumes the body is held at zero attitude, section 3):
# - Three orthogonal reaction wheels hold the body. Sizing: the attitude-joint coupling of this
#   geometry (columns 4-7 of the eq. (11) inertia, computed by the multibody plant over all
#   gimbal angles within +-92 deg) is at most 4.84 kg m^2 per gimbal axis. For a design gimbal
#   profile of |rate| <= 3 deg/s and |acceleration| <= 0.5 deg/s^2 (a tracking antenna; the
#   Fig. 2 command has no printed scale), four gimbals exchange at most
#   4 x 4.84 x 0.0524 = 1.0 N m s with the body and push it with at most
#   4 x 4.84 x 0.0087 = 0.17 N m (all four aligned, the worst case). A 20 N m s / 0.2 N m wheel
#   (the usual class for a ~630 kg bus; rotor 0.05 kg m^2 at 4000 rpm = 418.9 rad/s gives
#   20.9 N m s) covers the torque and leaves most of its momentum for secular disturbances
#   between unloads. The wheels are part of the 597 kg and of I_c (the rotors' axial inertia
#   is carved out of I_c by the plant).
# - Gimbal motors: the joint-axis inertias (diagonal of the eq. (11) matrix) are 0.70-1.74
#   kg m^2, so 0.5 deg/s^2 needs 0.015 N m; 0.1 N m gives 6x margin for friction and cable-wrap
#   stiffness, and stays at half the wheel torque, so the wheels can still hold the body
#   against a gimbal motor stuck at its limit.
# - Travel: +-90 deg on every axis (two axes then cover a hemisphere); the paper gives none.
name: gou_li_three_body
description: central body with two two-axis tracking antennas (seed 000), three reaction wheels
body:
  mass_kg: 597.0                          # m_c
  com_B_m: [-0.0886, -0.0004, -0.0030]    # rho_c = (-88.6, -0.4, -3.0) mm
  inertia_kg_m2:                          # I_c, about the body centre of mass, B axes
    - [150.4,   7.3,   5.7]
    - [  7.3, 154.1,   3.7]
    - [  5.7,   3.7, 159.1]
wheels:
  - name: rw_x
    axis_B: [1, 0, 0]
    inertia_kg_m2: 0.05
    max_torque_Nm: 0.2
    max_speed_rad_s: 418.9
  - name: rw_y
    axis_B: [0, 1, 0]
    inertia_kg_m2: 0.05
    max_torque_Nm: 0.2
    max_speed_rad_s: 418.9
  - name: rw_z
    axis_B: [0, 0, 1]
    inertia_kg_m2: 0.05
    max_torque_Nm: 0.2
    max_speed_rad_s: 418.9
appendages:
  - name: antenna_x                       # epsilon_ax, the forward antenna, +X face
    parent: body
    mount_m: [0.8004, 0.0023, -0.9460]    # r_ax = (800.4, 2.3, -946.0) mm
    mount_dcm_PM:                         # epsilon_ax^0 -> B: columns (Y_B, Z_B, X_B)
      - [0, 0, 1]
      - [1, 0, 0]
      - [0, 1, 0]
    joints:                               # 2(beta_x) then 1(alpha_x)
      - {name: beta_x, axis: y, min_rad: -1.5707963267948966, max_rad: 1.5707963267948966, max_torque_Nm: 0.1}
      - {name: alpha_x, axis: x, min_rad: -1.5707963267948966, max_rad: 1.5707963267948966, max_torque_Nm: 0.1}
    mass_kg: 17.5                         # m_ax
    com_m: [0.0117, 0.0031, 0.140]        # rho_ax = (11.7, 3.1, 140) mm, epsilon_ax axes
    inertia_kg_m2: [1.4, 1.4, 0.7]        # I_ax = diag, about its centre of mass
  - name: antenna_z                       # epsilon_az, the earth-pointing antenna, +Z face
    parent: body
    mount_m: [0.8004, 0.0023, 0.9340]     # r_az = (800.4, 2.3, 934.0) mm
    joints:                               # 1(alpha_z) then 2(beta_z); mount frame = B axes
      - {name: alpha_z, axis: x, min_rad: -1.5707963267948966, max_rad: 1.5707963267948966, max_torque_Nm: 0.1}
      - {name: beta_z, axis: y, min_rad: -1.5707963267948966, max_rad: 1.5707963267948966, max_torque_Nm: 0.1}
    mass_kg: 17.5                         # m_az = m_ax
    com_m: [0.0117, 0.0031, 0.140]        # rho_az = rho_ax, epsilon_az axes
    inertia_kg_m2: [1.4, 1.4, 0.7]        # I_az = I_ax
