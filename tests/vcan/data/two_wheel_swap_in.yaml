# The skeleton's two-wheel damping with wheel rw_y replaced by a device no code of the testbed
# implements (tests/vcan/foreign_wheel.py on vcan0, CiA 402-style objects and units): only the
# gateway's device entry changes - its node id, its profile, and where the plant takes the
# wheel's torque from (the device's own telemetry, as for a real wheel on the bench).
scenario: two_wheel_swap_in
description: two-wheel rate damping with one wheel swapped for a foreign CANopen device
spacecraft: ../../../config/spacecraft/two_wheel_skeleton.yaml
duration_s: 100
time:
  mode: lockstep
  physics_rate_hz: 1000
  control_rate_hz: 10
initial_state:
  q_BN: [1, 0, 0, 0]
  omega_BN_B_deg_s: [0.6017, -0.5014, 0.6217]
  wheel_momentum_Nms: [0.6, 0.8]
adcs:
  law: two_wheel_damping
  damping_gain_Nms_per_rad: [3.0, 3.0]
nodes:
  - {name: dynamics, type: dynamics}
  - {name: sensors, type: sensors}
  - {name: adcs, type: adcs}
  - name: can-gateway
    type: can-gateway
    params:
      devices:
        - {wheel: rw_x, node_id: 0x11}
        - wheel: rw_y
          node_id: 0x22
          profile: ../../../config/devices/examples/cia402_style_wheel.yaml
          plant_effect: telemetry
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
criteria:
  - {name: rate_reduced_3x, metric: rate_reduction, op: ">=", limit: 3}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: wheels_take_up_body_loss, metric: momentum_transfer_error_rel, op: "<=", limit: 1.0e-6}
