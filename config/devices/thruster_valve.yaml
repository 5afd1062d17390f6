# Emulated thruster-valve bank (CANopen device, config/devices/thruster_valve.eds).
#
# `model:` holds the physical parameters of the emulated device, read by the device process
# with hil::thruster_driver::load_valve_params() (nodes/thruster_driver/valve_model.hpp, where
# every equation is written down; units in the key names). Every key is required; an unknown
# key is an error (typo check).
#
# Datasheet class: a 1 N hydrazine monopropellant catalytic thruster with its solenoid flow-
# control valve, as flown on small satellites and on larger ones for fine attitude control
# (Aerojet Rocketdyne MR-103 / ArianeGroup 1 N CHT class). Values are rounded, class-typical
# numbers, not one vendor's data sheet: ~1 N at beginning of life, steady-state Isp ~220 s,
# blow-down feed from ~22 bar down to ~5.5 bar (blow-down ratio ~4), valve response ~5 ms
# opening and ~5 ms closing, minimum impulse bit of the order of 0.01 N s (a ~10 ms pulse).
#
# What the spacecraft model gives instead (the runtime fills ValveParams::valves from the
# thrusters of config/spacecraft/*.yaml): each valve's thrust_N (one nozzle), its nozzle
# count (2 for a couple), its isp_s when given (else isp_s below) and its min_on_time_s
# (applied together with 0x2001 below, the larger wins). nominal_thrust_N is only the default
# for a device run without a spacecraft.
#
# Other top-level keys (eds:, identity:, commands:, telemetry:, ...) belong to the CAN gateway's
# device profile (nodes/common/device_profile.hpp) and are not read by the model.
# --- Gateway side (nodes/common/device_profile.hpp): how the CAN gateway finds, checks and
# talks to this device. A real valve driver takes this one's place with a profile of its own.
eds: thruster_valve.eds
identity: {vendor_id: 0x00000000, product_code: 0x00000002, revision: 0x00010000}
heartbeat_consumer_ms: 500
boot_timeout_ms: 5000
configure:
  - {index: 0x1019, sub: 0, value: 240}   # the gateway's SYNC carries a counter 1..240
commands:
  on_time_s: {index: 0x2000, sub_first: 1, scale: 1.0e-6}   # RPDO k: valves 2k-1, 2k [us]
telemetry:
  on_time_s: {index: 0x2100, sub_first: 1, scale: 1.0e-6}   # TPDO k: delivered (impulse-equivalent) [us]

# --- Device side: the emulated valves' physics.
model:
  # Valve timing. ~5 ms both ways is the class of a torque-motor / solenoid thruster valve.
  # Equal delays keep the impulse of a command equal to F * on-time (it is only shifted by the
  # delay): the paper scenarios (Zhang-Hao jets, 4 ms minimum on-time, 10 Hz control) rely on
  # that impulse bit.
  opening_delay_s: 0.005
  closing_delay_s: 0.005
  # Thrust build-up and tail: first-order fill / empty of the volume downstream of the seat
  # through the throat, one time constant both ways (a warm catalyst bed in pulse mode: a few
  # ms; cold-bed starts are slower and not modelled). Equal constants make the rise deficit
  # equal the tail's impulse, again keeping the impulse bit F * on-time.
  rise_time_constant_s: 0.004
  decay_time_constant_s: 0.004
  # 1 N class thrust at the beginning-of-life pressure below (default per valve only).
  nominal_thrust_N: 1.0
  # Steady-state vacuum Isp of the 1 N hydrazine class (~200-225 s); held constant over the
  # blow-down (the real one falls a few per cent at low feed pressure).
  isp_s: 220.0
  # Shortest drive pulse the electronics executes, written into 0x2001 [us] (= its EDS
  # default, 2000 us). The thruster's own minimum on-time (its minimum impulse bit, ~10 ms for
  # the hydrazine class, 4 ms in the paper scenarios) comes per valve from the spacecraft.
  min_on_time_s: 0.002
  # Propellant load: 4 kg of hydrazine (the EDS default of 0x2300, 4000000 mg), a small
  # satellite's attitude-control budget.
  propellant_mass_kg: 4.0
  # Beginning-of-life tank pressure, 22 bar (upper end of the class's 5.5-22 bar feed range;
  # the EDS default of 0x2301). The nominal thrust holds at this pressure.
  tank_pressure_Pa: 2.2e6
  # Pressurant (helium / nitrogen) volume at beginning of life: blow-down ratio 4 over the
  # load, V_gas0 = V_prop / (4 - 1) = (4.0 kg / 1004 kg/m^3) / 3 = 1.33 L, so the pressure ends
  # at ~5.5 bar when the tank is empty (isothermal).
  pressurant_volume_m3: 1.33e-3
  # Hydrazine density at 25 degC (physics: 1.004 g/cm^3).
  propellant_density_kg_m3: 1004.0
  # Fault monitor (chamber-pressure / valve-current signature): a mismatch of more than 10 % of
  # the expected window impulse, and at least 0.5 ms of equivalent on-time (well above the
  # integration noise, well below the 2 ms shortest pulse), is a fault.
  fault_detect_fraction: 0.1
  fault_detect_min_s: 0.0005
  # The scenarios start in orbit with the propulsion system armed: latch valve open. A bistable
  # latch valve keeps its position through a reset of the electronics.
  latch_open_at_power_on: true
