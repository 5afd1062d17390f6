# config/devices/gimbal_motor.yaml: the emulated two-axis gimbal drive behind
# config/devices/gimbal_motor.eds, modelled as a small antenna pointing mechanism (APM): hybrid
# stepper motor through a harmonic drive on each axis, absolute encoder on the output.
#
# `model:` holds the physical parameters the device model (nodes/gimbal_driver/gimbal_model.hpp,
# load_gimbal_params) reads, each with where its value comes from. Angles are in degrees here,
# radians in the code. Datasheet-class values: typical of the small stepper/harmonic-drive
# APMs flown on LEO/GEO satellites for X/Ka-band antennas, not one vendor's part.
#
# The spacecraft file wins where it says something about a joint: the runtime overwrites
# max_torque_Nm and the hard stops (hard_stop_deg) with the joint's max_torque_Nm and
# min_rad/max_rad, and may overwrite joint_inertia_kg_m2 with the joint-axis inertia of the
# plant's mass matrix. The values below are the device's own, used when the spacecraft does not
# give them.
#
# Other top-level keys (eds:, identity:, commands:, telemetry:) belong to the gateway and the
# runtime; the model loader only sees `model:`.
# --- Gateway side (nodes/common/device_profile.hpp): how the CAN gateway finds, checks and
# talks to this device. A real drive takes this one's place with a profile of its own.
eds: gimbal_motor.eds
identity: {vendor_id: 0x00000000, product_code: 0x00000003, revision: 0x00010000}
heartbeat_consumer_ms: 500
boot_timeout_ms: 5000
configure:
  - {index: 0x1019, sub: 0, value: 240}   # the gateway's SYNC carries a counter 1..240
  - {index: 0x2000, sub: 1, value: 2}     # torque mode, axis 1: the flight software (Gou-Li
  - {index: 0x2000, sub: 2, value: 2}     # PID + feed-forward) computes joint torques
commands:
  torque_Nm: {index: 0x2003, sub_first: 1, scale: 1.0e-6}   # RPDO3 [1e-6 N m]
telemetry:
  angle_rad: {index: 0x2100, sub_first: 1, scale: 1.0e-6}   # TPDO1 encoder angles [1e-6 rad]
  rate_rad_s: {index: 0x2101, sub_first: 1, scale: 1.0e-6}  # TPDO2 measured rates [1e-6 rad/s]
  torque_Nm: {index: 0x2104, sub_first: 1, scale: 1.0e-6}   # TPDO4 applied torques [1e-6 N m]
  status: {index: 0x2102, sub_first: 1}                     # TPDO3 (every 10th SYNC)

# --- Device side: the emulated drive's physics.
model:
  # --- Drive train ---------------------------------------------------------------------------
  # 1.8 deg hybrid stepper (200 full steps/rev) through a 100:1 harmonic drive (CSF-11-100
  # class): 1.8 / 100 = 0.018 deg per output step, inside the 0.01-0.1 deg of APM datasheets.
  step_deg: 0.018
  # Harmonic drives are sold as "zero backlash"; their lost motion is < 1 arcmin (0.017 deg)
  # in the catalogues; 0.01 deg is a worn-in unit of that class.
  backlash_deg: 0.01
  # 19-bit single-turn absolute optical encoder on the output shaft: 2 pi / 2^19 = 12.0 urad
  # = 0.0007 deg, an order finer than the step.
  encoder_bits: 19
  # Size-11/14 hybrid stepper: ~0.1 N m holding torque at ~1 A phase current.
  torque_constant_Nm_per_A: 0.1
  # The harmonic drive above.
  gear_ratio: 100
  # Harmonic drive efficiency at low speed and light load: 60-80 % in catalogue curves; the
  # low end (cold, low speed) is taken. Output-referred kt = 0.1 x 100 x 0.6 = 6 N m/A.
  gear_efficiency: 0.6
  # Motor torque rating at the output. The Gou-Li spacecraft gives 0.1 N m per joint (0.5 deg/s^2
  # on 1.74 kg m^2 needs 0.015 N m: 6x margin), which overrides this; same value here.
  max_torque_Nm: 0.1

  # --- Motion limits (position and rate modes; the rate limit also bounds torque mode) ---------
  # APM datasheets: 1-5 deg/s slew. 3 deg/s is the spacecraft's design gimbal profile bound
  # (gou_li_three_body.yaml), above the 2 deg/s of the gou_li_tracking command. Written to
  # 0x2201 at configure.
  rate_limit_deg_s: 3.0
  # Reference profile acceleration: 0.1 N m on the largest joint inertia (1.74 kg m^2) gives
  # 3.3 deg/s^2; 1 deg/s^2 leaves 3x for the servo's error correction and the body coupling.
  accel_limit_deg_s2: 1.0

  # --- Servo (position and rate modes): tau = J (w^2 e + 2 zeta w e') -------------------------
  # 3 rad/s, the antenna bandwidth of the gou_li scenarios; w x 20 ms SYNC period = 0.06, far
  # inside the sampled-data stability bound (the model refuses w dt > 0.5).
  servo_bandwidth_rad_s: 3.0
  # Critically damped: no overshoot of the antenna after a slew.
  servo_damping: 1.0
  # Servo gain inertia when the runtime does not give one: the joint-axis inertias of the
  # gou_li antennas are 0.70-1.74 kg m^2 (spacecraft file comment); 1 kg m^2 keeps the true
  # bandwidth within 0.76-1.2 x w over that range.
  joint_inertia_kg_m2: 1.0
  # In position when the output is within this of the command: the step (0.018) plus half the
  # backlash (0.005) rounded up.
  in_position_window_deg: 0.02

  # --- Travel -----------------------------------------------------------------------------------
  # Mechanical (hard) stops at +-90 deg: the travel of the gou_li joints (two axes then cover a
  # hemisphere). Overridden by the spacecraft joint's min_rad/max_rad.
  hard_stop_deg: 90.0
  # Soft limit (0x2200) this far inside the hard stops. The profile itself brakes to land on
  # the soft limit (position targets are clipped to it, the rate profile brakes ahead of it), so
  # the margin only has to hold what the servo adds (tracking error, overshoot under body
  # coupling: 0.01-0.1 deg class) plus step and backlash; 2 deg keeps a 20x reserve and is
  # 0.7 s of travel at the rate limit.
  soft_limit_margin_deg: 2.0
  # Emulated end stop (and seized-gear holding) spring-damper: J w_s^2 = 100 N m/rad on 1 kg m^2,
  # so the 0.1 N m motor pushes 1 mrad (0.06 deg) into it. Stiffer would be truer to a metal stop
  # but a spring sampled every 20 ms is only stable for w_s dt well below 1 (0.2 here).
  hard_stop_bandwidth_rad_s: 10.0
  # Damping of the stop: 0.7 stops a 3 deg/s impact without rebound beyond a few percent.
  hard_stop_damping: 0.7
