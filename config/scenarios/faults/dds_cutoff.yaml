# A node cut off from the DDS domain, on the walking-skeleton spacecraft damping its rate with
# two wheels, in real time: at 8 s `hil run` cuts the sensors node off for 3 s of wall time
# (kind dds_cutoff: the node keeps running, but Cyclone drops everything it sends and receives).
# The flight software watches its inputs with DDS QoS (nodes/common/stream_watch.hpp):
#  - the gyro and star-tracker streams miss their deadline (0.5 s) -> dds_deadline_missed;
#  - their writer's liveliness lease (2 s) runs out -> dds_liveliness_lost;
#  - when the cut is over, samples flow and the writer is alive again -> dds_stream_back,
#    dds_liveliness_back.
# While the gyro is silent the flight software has nothing to command with; the wheels hold the
# last torque they were given, and the damping takes over again when the samples come back.
# process_hang.yaml hangs nodes in lockstep, where a silent node stops sim time instead.
scenario: dds_cutoff
description: skeleton damping, the sensors node cut off from the DDS domain for 3 s
spacecraft: ../../spacecraft/two_wheel_skeleton.yaml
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
faults:
  - {name: sensors_cut_off, target: sensors, kind: dds_cutoff, at_s: 8, params: {duration_s: 3}}
criteria:
  - {name: injected, metric: faults_injected, op: ">=", limit: 1}
  - {name: detected, metric: faults_detected, op: ">=", limit: 1}
  - {name: deadline_within_1s, metric: fault_detection_latency_max_s, op: "<=", limit: 1.0}
  - {name: both_streams_late, metric: dds_deadlines_missed, op: ">=", limit: 2}
  - {name: liveliness_lost, metric: dds_liveliness_losses, op: ">=", limit: 2}
  - {name: actuators_rested, metric: actuators_rested, op: ">=", limit: 1}   # no gyro: torques to 0
  - {name: no_unexplained_alarm, metric: fault_detections_unexpected, op: "<=", limit: 0}
  - {name: momentum_conserved, metric: momentum_drift_rel, op: "<=", limit: 1.0e-6}
  - {name: rate_reduced, metric: rate_reduction, op: ">=", limit: 1.5}
  - {name: no_heap_in_node_loops, metric: loop_heap_allocations, op: "<=", limit: 0}
