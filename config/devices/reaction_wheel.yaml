# Emulated reaction wheel: the device profile of config/devices/reaction_wheel.eds.
#
# `model:` holds the physical parameters of the emulated drive and rotor losses that
# nodes/rw_driver/reaction_wheel_model.hpp simulates (every equation is in that header); it is
# read by hil::rw_driver::load_reaction_wheel_params(), which refuses unknown keys and values
# out of range with FILE:LINE. The other top-level keys (eds, identity, commands, telemetry, ...)
# belong to the gateway's device profile (nodes/common/device_profile.hpp) and are not read here.
#
# The wheel's size, max_torque_Nm (-> object 0x2200) and max_speed_rad_s (-> 0x2201), is NOT
# here: it comes from the spacecraft file's wheels[i] entry (the paper scenarios use 0.1 N m /
# 628 rad/s rotors of 0.01-0.02 kg m^2, and 0.2 N m / 419 rad/s rotors of 0.05 kg m^2), and the
# device runtime fills it in. One set of drive parameters below therefore serves both wheel
# sizes: it is a generic datasheet-class small-satellite wheel drive (0.1-0.2 N m, 0.2-20 N m s
# class), not one vendor's product, and every value is sized so that the 0.2 N m wheel gets
# its full torque continuously without tripping a protection.
#
# Checks that the values keep the paper controllers' criteria reachable:
# - Torque lag 15 ms against control periods of 20 ms (50 Hz) and 100 ms (10 Hz): phase lag at
#   the fastest loop bandwidth used (3 rad/s, antenna tracking) is atan(3 x 0.015) = 2.6 deg.
# - Friction at the largest wheel speeds the scenarios reach (~2.3 N m s in a 0.01 kg m^2 rotor,
#   230 rad/s): 3e-4 + 2.3e-4 = 5.3e-4 N m, 0.5 % of the 0.1 N m torque: the controllers'
#   feedback absorbs it as a small disturbance (it moves momentum between rotor and body; the
#   total is conserved).
# - Tach quantisation 0.01 rad/s = 1e-4 N m s in a 0.01 kg m^2 rotor, a tenth of the
#   1e-3 N m s residual momentum of the Zhang & Hao damping run.
# --- Gateway side (nodes/common/device_profile.hpp): how the CAN gateway finds, checks and
# talks to this device. A real wheel takes this one's place with a profile of its own.
eds: reaction_wheel.eds
identity: {vendor_id: 0x00000000, product_code: 0x00000001, revision: 0x00010000}
heartbeat_consumer_ms: 500      # 5x the device's 100 ms producer time (0x1017)
boot_timeout_ms: 5000
configure:                      # SDO downloads at boot (CiA 302-style configuration)
  - {index: 0x1019, sub: 0, value: 240}   # the gateway's SYNC carries a counter 1..240
  - {index: 0x2000, sub: 0, value: 0}     # torque mode
commands:
  torque_Nm: {index: 0x2001, sub: 0, scale: 1.0e-6}     # RPDO1 bytes 0-3 [1e-6 N m]
telemetry:
  speed_rad_s: {index: 0x2100, sub: 0, scale: 1.0e-3}   # TPDO1 bytes 0-3 [1e-3 rad/s]
  torque_Nm: {index: 0x2101, sub: 0, scale: 1.0e-6}     # TPDO1 bytes 4-7 [1e-6 N m]
  status: {index: 0x2104, sub: 0}                       # TPDO2 (on change)

# --- Device side: the emulated drive's physics.
model:
  # [N m/A] motor torque constant kt. Brushless DC wheel motors on a 28 V bus with 0.1-0.2 N m
  # rating are wound for 0.03-0.1 N m/A (a few A at full torque); 0.05 N m/A gives 2 A at
  # 0.1 N m and 4 A at 0.2 N m.
  torque_constant_Nm_A: 0.05
  # [A] drive current limit. kt x i_max = 0.25 N m: 25 % above the largest wheel rating used
  # (0.2 N m), so the torque limit 0x2200 is the one that acts in normal use and the current
  # limit only guards against 0x2200 being raised by SDO beyond what the electronics deliver.
  max_current_A: 5.0
  # [ohm] winding resistance (phase to phase). Small wheel motors: 0.3-2 ohm. Copper loss at
  # 0.1 N m: 2^2 x 0.6 = 2.4 W; at 0.2 N m: 9.6 W.
  winding_resistance_ohm: 0.6
  # [s] motor torque time constant (current-loop response plus electrical L/R): 10-20 ms is the
  # torque rise time class small-wheel datasheets give; 15 ms (see the phase-lag check above).
  motor_time_constant_s: 0.015
  # [N m] bearing Coulomb drag. Preloaded, oil-lubricated angular-contact bearing pairs of
  # small wheels: 1e-4..5e-4 N m; 3e-4 N m.
  coulomb_friction_Nm: 3.0e-4
  # [N m s/rad] viscous drag (lubricant, windage in the sealed housing): 6e-4 N m at 628 rad/s,
  # so total drag at full speed ~1 mN m (~1 % of the 0.1 N m rating). A free 0.01 kg m^2 rotor
  # coasts from 628 rad/s to rest in J/b ln(1 + b w0/c) = 1e4 ln(3.1) = 3.1 h, the order of
  # magnitude of small-wheel coast-down times.
  viscous_friction_Nm_s_rad: 1.0e-6
  # [rad/s] speed below which the Coulomb part fades (tanh(w / w_s)), a numerical choice, not a
  # bearing property: it must exceed c dt / J = 3e-4 x 0.1 / 0.01 = 3e-3 rad/s so that a wheel at
  # rest held by a 0.1 s zero-order hold does not chatter; 0.05 rad/s (0.5 rpm) is well above it
  # and small against any operating speed.
  friction_smoothing_rad_s: 0.05
  # [rad/s] tachometer resolution: speed telemetry of small wheels resolves ~0.1 rpm
  # (0.0105 rad/s); 0.01 rad/s (see the momentum check above).
  tach_resolution_rad_s: 0.01
  # [A] current measurement LSB: a 12-bit ADC over +-8 A gives 4 mA; 1 mA = the unit of 0x2102.
  current_resolution_A: 0.001
  # [N m s/rad] speed-mode PI proportional gain, run at the SYNC rate (10-50 Hz). kp dt / J =
  # 0.02 x 0.1 / 0.01 = 0.2 per period in the worst case (smallest rotor, slowest SYNC): well
  # inside discrete stability; closed-loop bandwidth kp / J = 2 rad/s (0.01 kg m^2) to
  # 0.4 rad/s (0.05 kg m^2).
  speed_kp_Nm_s_rad: 0.02
  # [N m/rad] speed-mode PI integral gain (removes the friction offset). With kp above:
  # natural frequency sqrt(ki/J) = 1 rad/s, damping kp / (2 sqrt(ki J)) = 1.0 for J = 0.01;
  # 0.45 rad/s and 0.45 for J = 0.05.
  speed_ki_Nm_rad: 0.01
  # [J/K] thermal capacity of the motor/housing node (~0.17 kg of aluminium and copper x
  # ~900 J/(kg K)).
  thermal_capacity_J_K: 150.0
  # [K/W] thermal resistance to the spacecraft mount (conductive bolted interface plus
  # radiation): 4 K/W gives a 600 s thermal time constant and a steady rise of 9.6 K at
  # continuous 0.1 N m, 38 K at continuous 0.2 N m (58 degC, below the 80 degC limit).
  thermal_resistance_K_W: 4.0
  # [degC] mount (interface) temperature, also the initial temperature: a room-temperature
  # bench / a temperate spacecraft interior; the EDS default of 0x2103 is 200 (20.0 degC).
  ambient_temperature_C: 20.0
  # [-] share of the bearing loss that heats the motor node (the bearings sit at the motor; the
  # rest leaves through the rotor and housing). At 628 rad/s the bearings dissipate ~0.6 W.
  friction_heat_fraction: 0.5
  # [degC] over-temperature limit: EMCY 0x4210 and the drive cuts the torque to zero. Wheel
  # qualification ranges end around +60..+80 degC operating; 80 degC.
  overtemperature_C: 80.0
  # [K] the drive resumes below 80 - 10 = 70 degC.
  overtemperature_hysteresis_K: 10.0
  # [-] over-speed EMCY 0x8400 above 1.05 x max speed: the drive itself stops accelerating at
  # max speed, so this trips only when something else spins the rotor (or 0x2201 is lowered).
  overspeed_factor: 1.05
  # [s] current demand above the current limit tolerated this long before EMCY 0x2310
  # (continuous over-current). Drives trip continuous over-current after 0.1-1 s; 0.2 s.
  overcurrent_time_s: 0.2
  # --- Faults (object 0x2203, injected by SDO; see nodes/rw_driver/README.md) ---------------
  # [s] time constant of a seized rotor's stop (0x2203 sub1): the bearing's lock torque takes
  # the rotor from w to w exp(-dt/tau) per SYNC period dt, whatever the motor does. 20 ms: from
  # 628 rad/s the rotor is below 4.2 rad/s (e^-5) 0.1 s after the seizure and reads 0 (below
  # 0.005 rad/s) after 0.24 s; a 0.05 kg m^2 rotor at full speed dumps its 31 N m s into the body within
  # ~0.1 s, the impulse that makes a seizure the severe fault it is. Unconditionally stable at
  # any SYNC period (see reaction_wheel_model.hpp, step 6).
  seizure_time_constant_s: 0.02
  # Stall detection (EMCY 0x7121 "motor blocked"): a demand above stall_torque_Nm while the
  # measured speed stays below stall_speed_rad_s for stall_time_s. 0.01 rad/s = one tachometer
  # step: "stalled" reads 0, |w| < 0.005 rad/s. No healthy rotor of the spacecraft files
  # (0.01..0.05 kg m^2) stays in that band under more than 0.01 N m for 0.1 s: the heaviest
  # crosses its 0.01 rad/s width in 0.01 x 0.05 / 0.0097 = 0.05 s (friction at rest is faded
  # to ~3e-5 N m), half the stall time, and from rest it leaves it within 0.1 s despite the
  # 15 ms torque lag; 0.01 N m is 10 % of the 0.1 N m wheels' rating (5 % of 0.2 N m), 30x the
  # bearing friction a controller holding a wheel near rest would command. A seized rotor under
  # more than 0.01 N m is flagged ~0.1 s after it stopped; under less (a rate-damping law with
  # small rates) the drive cannot tell it from a slow wheel and raises nothing.
  stall_torque_Nm: 0.01
  stall_speed_rad_s: 0.01
  # [s] a stall lasting this long raises 0x7121: 100 ms (at a 10 Hz SYNC: one full period).
  stall_time_s: 0.1
