# Profile of a reaction wheel the testbed has no code for (CiA 402-style objects and units):
# what a scenario names to put such a device on the bus in place of an emulated wheel. The
# gateway learns its frames from its EDS; the units from the scales below. See docs/swap-in.md.
eds: cia402_style_wheel.eds
identity: {vendor_id: 0x00000ABC, product_code: 0x00402001, revision: 0x00020000}
heartbeat_consumer_ms: 500
boot_timeout_ms: 8000
configure:
  - {index: 0x1017, sub: 0, value: 100}         # producer heartbeat 100 ms
commands:
  torque_Nm: {index: 0x6071, sub: 0, scale: 1.0e-4}    # per mille of the 0.1 N m rated torque
telemetry:
  speed_rad_s: {index: 0x606C, sub: 0, scale: 1.0e-3}
  torque_Nm: {index: 0x6077, sub: 0, scale: 1.0e-4}
