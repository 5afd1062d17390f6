# Seed 001's spacecraft with its single jet made redundant: jet_y (prime) and jet_y_b (redundant)
# give the same torque and sit on two valve banks, each behind its own latch valve (two thruster
# devices on the CAN bus), the usual A/B thruster branches. The flight software fires the prime
# jet and switches to the redundant one when the prime is isolated
# (config/scenarios/faults/valve_stuck_open_isolated.yaml).
name: zhang_hao_two_wheel_two_jet
description: seed 001 (two coplanar wheels, x and y) with a redundant pair of jets on +y, torque along -x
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
  - name: jet_y                  # branch A
    position_B_m: [0, 0.55, 0]   # on the +y axis
    direction_B: [0, 0, -1]      # force on the spacecraft; torque (-0.275, 0, 0) N m
    thrust_N: 0.5
    min_on_time_s: 0.004
    isp_s: 65.0
  - name: jet_y_b                # branch B: the same torque
    position_B_m: [0, 0.55, 0]
    direction_B: [0, 0, -1]
    thrust_N: 0.5
    min_on_time_s: 0.004
    isp_s: 65.0
