#!/usr/bin/env bash
# Multi-host runs on the project's own hosts: three network namespaces (bench, plant, sensors)
# joined by veth pairs to a bridge in a fourth (the switch), each with its own address, its own
# loopback and nothing else. Every host runs `hil run SCENARIO --hosts FILE --host NAME`; the
# nodes meet over DDS only (the CAN nodes stay together on the bench: the userspace CAN bus is
# an abstract UNIX socket, one per network namespace).
#   1. two_wheel_damping (lockstep), multicast discovery: every host passes its share, and the
#      plant host's metrics are exactly those of the same scenario on one host.
#   2. sensor_link_down.yaml (real time), unicast discovery (peers from the hosts file): the
#      sensors host's link goes down for 3 s; the flight software (bench) detects the lost
#      deadline and liveliness and rests the actuators, the damping goes on after it.
# Usage: multi_host.sh HIL_EXE SOURCE_DIR WORK_DIR. Exit 0 passed, 1 failed, 77 skipped (no
# network namespaces here: not root, or no CAP_NET_ADMIN).
set -uo pipefail
hil=$1 src=$2 work=$3
py=/usr/bin/python3
rm -rf "$work" && mkdir -p "$work"
tag="h$$"
sw="hil-$tag-sw"
hosts=(bench plant sensors)
pids=()

cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  for h in "${hosts[@]}"; do ip netns del "hil-$tag-$h" 2>/dev/null; done
  ip netns del "$sw" 2>/dev/null
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
step() { echo "== $*"; }

if ! err=$(ip netns add "$sw" 2>&1); then
  echo "SKIP: cannot make a network namespace here (ip netns add: $err); the multi-host test needs root or CAP_NET_ADMIN"
  exit 77
fi
# The switch: a bridge that floods multicast (no IGMP snooping: no querier on this network).
ip -n "$sw" link set lo up
ip -n "$sw" link add br0 type bridge mcast_snooping 0 || fail "cannot make the bridge"
ip -n "$sw" link set br0 up
i=1
for h in "${hosts[@]}"; do
  ns="hil-$tag-$h"
  ip netns add "$ns" || fail "ip netns add $ns"
  ip link add eth0 netns "$ns" type veth peer name "p-$h" netns "$sw" || fail "veth pair for $h"
  ip -n "$sw" link set "p-$h" master br0 up
  ip -n "$ns" addr add "10.213.0.$i/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" link set lo up
  i=$((i + 1))
done
step "hosts: bench 10.213.0.1, plant 10.213.0.2, sensors 10.213.0.3 (namespaces hil-$tag-*)"

write_hosts() {  # FILE DISCOVERY
  cat > "$1" <<YAML
# Which host runs which node (tests/netns/multi_host.sh makes these hosts).
dds: {discovery: $2}
hosts:
  - {name: bench, address: 10.213.0.1, interface: eth0, nodes: [adcs, can-gateway, rw-x, rw-y]}
  - {name: plant, address: 10.213.0.2, interface: eth0, nodes: [dynamics]}
  - {name: sensors, address: 10.213.0.3, interface: eth0, nodes: [sensors]}
YAML
}
write_hosts "$work/hosts_multicast.yaml" multicast
write_hosts "$work/hosts_unicast.yaml" unicast

# Starts every host's launcher in its namespace: SCENARIO HOSTS_FILE TAG [extra hil run args]
start_hosts() {
  local scenario=$1 file=$2 run=$3
  shift 3
  pids=()
  for h in "${hosts[@]}"; do
    ip netns exec "hil-$tag-$h" "$hil" run "$scenario" --hosts "$file" --host "$h" --out "$work/$run-$h" \
      --no-progress --no-plots "$@" > "$work/$run-$h.txt" 2>&1 &
    pids+=($!)
  done
}
# Waits for every launcher; prints each host's verdict; returns 1 if any failed.
wait_hosts() {
  local run=$1 rc=0 k=0
  for h in "${hosts[@]}"; do
    wait "${pids[$k]}"
    local code=$?
    echo "   host $h: hil run exit $code ($(grep -E '^scenario ' "$work/$run-$h.txt" | head -1))"
    if [ "$code" -ne 0 ]; then
      rc=1
      sed 's/^/     | /' "$work/$run-$h.txt" | tail -40
    fi
    k=$((k + 1))
  done
  pids=()
  return $rc
}

step "1. two_wheel_damping on one host (the reference)"
ip netns exec "hil-$tag-plant" "$hil" run "$src/config/scenarios/two_wheel_damping.yaml" --out "$work/single" \
  --no-progress --no-plots > "$work/single.txt" 2>&1 || { cat "$work/single.txt"; fail "the one-host run failed"; }

step "1. two_wheel_damping on three hosts, multicast discovery"
start_hosts "$src/config/scenarios/two_wheel_damping.yaml" "$work/hosts_multicast.yaml" split
wait_hosts split || fail "a host's share of two_wheel_damping failed"
"$py" - "$work" <<'PY' || fail "the three-host run differs from the one-host run"
import json, sys
w = sys.argv[1]
single = json.load(open(f"{w}/single/summary.json"))
plant = json.load(open(f"{w}/split-plant/summary.json"))
bench = json.load(open(f"{w}/split-bench/summary.json"))
assert plant["host"]["name"] == "plant" and plant["host"]["discovery"] == "multicast", plant.get("host")
# The plant's own figures: every metric its dynamics node wrote, the same to the last bit.
dyn = json.load(open(f"{w}/split-plant/nodes/dynamics.json"))["metrics"]
ref = json.load(open(f"{w}/single/nodes/dynamics.json"))["metrics"]
# (Not the wall-clock ones: how fast the stack went is not a result.)
wall = {k for k in ref if k == "realtime_factor" or "wall" in k}
bad = [k for k in ref if k not in wall and (k not in dyn or dyn[k] != ref[k])]
print(f"   plant: {len(ref) - len(wall)} dynamics metrics compared (not {sorted(wall)}), {len(bad)} differ")
for k in ["rate_reduction", "momentum_drift_rel", "final_rate_rad_s"]:
    if k in ref: print(f"     {k}: one host {ref[k]!r}, three hosts {dyn.get(k)!r}")
assert not bad, f"differ: {[(k, ref[k], dyn.get(k)) for k in bad]}"
# Each criterion of the scenario is judged on some host, and passes there as on one host.
judged = {}
for h in ("bench", "plant", "sensors"):
    s = json.load(open(f"{w}/split-{h}/summary.json"))
    for c in s["criteria"]:
        judged.setdefault(c["name"], []).append((h, c["passed"]))
for c in single["criteria"]:
    where = judged.get(c["name"], [])
    print(f"     {c['name']}: one host {'pass' if c['passed'] else 'FAIL'}; hosts {where}")
    assert where, f"criterion {c['name']} judged on no host"
    assert all(p for _, p in where), f"criterion {c['name']} failed on a host"
# The bus is where the CAN nodes are: its traffic is the bench's to report.
assert bench["metrics"].get("can_frames", 0) > 0, "the bench host reports no CAN traffic"
PY

step "2. sensor_link_down on three hosts, unicast discovery; the sensors host's link down for 3 s"
start_hosts "$src/tests/netns/sensor_link_down.yaml" "$work/hosts_unicast.yaml" linkdown --no-record
# The plant starts tick 0 once every node is active: from then on, sim time is wall time.
for _ in $(seq 1 300); do
  grep -q "plant running" "$work/linkdown-plant/logs/dynamics.log" 2>/dev/null && break
  sleep 0.1
done
grep -q "plant running" "$work/linkdown-plant/logs/dynamics.log" 2>/dev/null || fail "the plant did not start within 30 s"
sleep 8
ip -n "hil-$tag-sensors" link set eth0 down
echo "   sensors eth0 down at about t = 8 s"
sleep 3
ip -n "hil-$tag-sensors" link set eth0 up
echo "   sensors eth0 up at about t = 11 s"
wait_hosts linkdown || fail "a host's share of sensor_link_down failed"
"$py" - "$work" <<'PY' || fail "the link's loss was not detected as it should be"
import json, sys
w = sys.argv[1]
bench = json.load(open(f"{w}/linkdown-bench/summary.json"))
assert bench["host"]["discovery"] == "unicast", bench["host"]
for c in bench["criteria"] + json.load(open(f"{w}/linkdown-plant/summary.json"))["criteria"]:
    print(f"     {c['name']}: {c['value']} {c['op']} {c['limit']}: {'pass' if c['passed'] else 'FAIL'}")
# The detections name the silent node, and its streams came back.
ev = [e for e in bench.get("fault_events", []) if e.get("node") == "adcs"]
kinds = {(e.get("kind"), e.get("target")) for e in ev}
print(f"     flight software's events: {sorted(kinds)}")
for k in ["dds_deadline_missed", "dds_liveliness_lost", "dds_stream_back", "dds_liveliness_back"]:
    assert (k, "sensors") in kinds, f"no {k} on sensors from adcs: {sorted(kinds)}"
PY
step "passed"
