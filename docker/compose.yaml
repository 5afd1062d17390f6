# The bench of config/scenarios/two_wheel_damping.yaml, one service per node, meeting over DDS
# on this project's network (multicast discovery, as docker/hosts.yaml says). See docker/README.md.
#   docker build -f docker/Dockerfile -t hil-testbed .
#   docker compose -f docker/compose.yaml up
# Each service runs the launcher for its own node: hil run SCENARIO --hosts docker/hosts.yaml
# --host <service>; the plant (dynamics) waits until every node is active over DDS.
# The CAN nodes (can-gateway, rw-x, rw-y) share the gateway's network namespace and the
# userspace CAN bus sim:bench in it. Every run writes to /opt/hil/out/<service> (volume runs).
name: hil

services:
  dynamics:
    image: hil-testbed
    pull_policy: never        # built here (docker build ... -t hil-testbed), never pulled
    init: true
    command: [hil, run, config/scenarios/two_wheel_damping.yaml, --hosts, docker/hosts.yaml,
              --host, dynamics, --domain, "0", --out, /opt/hil/out/dynamics, --no-plots]
    volumes: [runs:/opt/hil/out]

  sensors:
    image: hil-testbed
    pull_policy: never
    init: true
    command: [hil, run, config/scenarios/two_wheel_damping.yaml, --hosts, docker/hosts.yaml,
              --host, sensors, --domain, "0", --out, /opt/hil/out/sensors, --no-plots]
    volumes: [runs:/opt/hil/out]

  adcs:
    image: hil-testbed
    pull_policy: never
    init: true
    command: [hil, run, config/scenarios/two_wheel_damping.yaml, --hosts, docker/hosts.yaml,
              --host, adcs, --domain, "0", --out, /opt/hil/out/adcs, --no-plots]
    volumes: [runs:/opt/hil/out]

  can-gateway:
    image: hil-testbed
    pull_policy: never
    init: true
    command: [hil, run, config/scenarios/two_wheel_damping.yaml, --hosts, docker/hosts.yaml,
              --host, can-gateway, --domain, "0", --can, "sim:bench",
              --out, /opt/hil/out/can-gateway, --no-plots]
    volumes: [runs:/opt/hil/out]

  rw-x:
    image: hil-testbed
    pull_policy: never
    init: true
    network_mode: "service:can-gateway"
    depends_on: [can-gateway]
    command: [hil, run, config/scenarios/two_wheel_damping.yaml, --hosts, docker/hosts.yaml,
              --host, rw-x, --domain, "0", --can, "sim:bench",
              --out, /opt/hil/out/rw-x, --no-plots]
    volumes: [runs:/opt/hil/out]

  rw-y:
    image: hil-testbed
    pull_policy: never
    init: true
    network_mode: "service:can-gateway"
    depends_on: [can-gateway]
    command: [hil, run, config/scenarios/two_wheel_damping.yaml, --hosts, docker/hosts.yaml,
              --host, rw-y, --domain, "0", --can, "sim:bench",
              --out, /opt/hil/out/rw-y, --no-plots]
    volumes: [runs:/opt/hil/out]

  # The live dashboard on the Docker host's port 8080 (http://localhost:8080/); it runs until
  # the stack is stopped.
  monitor:
    image: hil-testbed
    pull_policy: never
    init: true
    command: [hil, monitor, web, --listen, "0.0.0.0:8080", --domain, "0"]
    ports: ["8080:8080"]

volumes:
  runs:
