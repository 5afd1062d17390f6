# Which host runs which node of config/scenarios/two_wheel_damping.yaml, and how DDS finds the
# other hosts: one host per node, host name = node name = service name in docker/compose.yaml.
# Each service runs `hil run ... --hosts docker/hosts.yaml --host <its name>`.
dds:
  discovery: multicast        # or: unicast (then every host's address is a peer)
hosts:
  - name: dynamics
    address: dynamics         # the compose service name (compose's DNS)
    nodes: [dynamics]
  - name: sensors
    address: sensors
    nodes: [sensors]
  - name: adcs
    address: adcs
    nodes: [adcs]
  # The CAN nodes share one network namespace, the gateway's (the userspace CAN bus is an
  # abstract UNIX socket): the drivers' services have no address of their own and are reached
  # at the gateway's.
  - name: can-gateway
    address: can-gateway
    nodes: [can-gateway]
  - name: rw-x
    address: can-gateway
    nodes: [rw-x]
  - name: rw-y
    address: can-gateway
    nodes: [rw-y]
