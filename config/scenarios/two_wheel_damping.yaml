# Walking skeleton: two-wheel rate damping (eq. 16 of seed 001) through the whole process stack.
# The body starts at 1 deg/s about a direction with components on all three axes; the wheels
# hold 1 N m s in total. With no external torque the total angular momentum is conserved, so
# the wheels take up what the body loses; the z component leaves the body only through the
# gyroscopic coupling, which is why the run is long (gain and duration tuned offline: the rate
# falls ~60x in 200 s with d = 3 N m s/rad).
scenario: two_wheel_damping
description: two-wheel rate damping, 1 deg/s initial rate, wheels holding 1 N m s
spacecraft: ../spacecraft/two_wheel_skeleton.yaml
duration_s: 200
time:
  mode: lockstep
  physics_rate_hz: 1000
  control_rate_hz: 10
initial_state:
  q_BN: [1, 0, 0, 0]
  omega_BN_B_deg_s: [0.6017, -0.5014, 0.6217]   # |omega| = 1 deg/s
  wheel_momentum_Nms: [0.6, 0.8]                # |h| = 1 N m s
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
        - {wheel: rw_y, node_id: 0x12}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 0x12}}
criteria:
  - {name: rate_reduced_10x, metric: rate_reduction, op: ">=", limit: 10}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: wheels_take_up_body_loss, metric: momentum_transfer_error_rel, op: "<=", limit: 1.0e-6}
  - {name: can_traffic, metric: can_frames, op: ">", limit: 0}
  - {name: dds_traffic, metric: dds_samples, op: ">", limit: 0}
  - {name: five_nodes_alive, metric: nodes_alive_max, op: ">=", limit: 5}
  - {name: bus_load_under_50pct, metric: can_bus_load_pct, op: "<", limit: 50}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
  - {name: no_false_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
