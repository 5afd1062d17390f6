# The walking-skeleton damping in real time across three hosts (tests/netns/multi_host.sh):
# while it runs, the sensors host's network link goes down for 3 s of wall time. The flight
# software on the bench host watches its inputs with DDS QoS (nodes/common/stream_watch.hpp):
# the gyro and star-tracker streams miss their deadline (0.5 s) and their writer's liveliness
# lease (2 s) runs out; the flight software rests the actuators (no rate, no command); when
# the link is back the streams flow, the writer is alive again, and the damping goes on.
# As dds_cutoff.yaml, with a real link instead of an injected cut, and no fault to explain the
# detections (so no criterion on unexplained ones).
scenario: sensor_link_down
description: skeleton damping on three hosts, the sensors host's link down for 3 s
spacecraft: ../../config/spacecraft/two_wheel_skeleton.yaml
duration_s: 30
time:
  mode: realtime
  time_scale: 1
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
  # the bench host (flight software): the loss detected, the actuators rested
  - {name: both_streams_late, metric: dds_deadlines_missed, op: ">=", limit: 2}
  - {name: liveliness_lost, metric: dds_liveliness_losses, op: ">=", limit: 2}
  - {name: actuators_rested, metric: actuators_rested, op: ">=", limit: 1}
  # the plant host: the damping went on after the link came back
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: rate_reduced, metric: rate_reduction, op: ">=", limit: 1.5}
  - {name: six_nodes_alive, metric: nodes_alive_max, op: ">=", limit: 6}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
