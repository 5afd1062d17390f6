#!/bin/bash
# The CAN fault scenarios on real SocketCAN (inside the VM: scripts/vcan-vm): the fault layer
# (bus/can/fault_channel.hpp) over a SocketCAN channel, a device's bus-off and a babbling node on
# vcan0, each scenario's own criteria (detections, latencies, no unexplained alarm) as its verdict.
#   can_faults_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...
# Each SCENARIO runs with --can socketcan:vcan0 into RESULTS/<scenario name>/. Prints each run's
# wall time; exit 1 when a run failed, 3 for a missing interface.
set -u
build=${1:?usage: can_faults_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...}
results=${2:?usage: can_faults_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...}
shift 2
rm -rf "$results"
mkdir -p "$results"
ip link show vcan0 >/dev/null 2>&1 || { echo "can_faults_in_vm: no vcan0" >&2; exit 3; }
rc=0
for scenario in "$@"; do
  name=$(basename "$scenario" .yaml)
  t0=$(date +%s.%N)
  "$build/bin/hil" run "$scenario" --can socketcan:vcan0 --out "$results/$name" --no-progress --no-plots \
    --timeout 900 \
    >"$results/$name.stdout" 2>"$results/$name.stderr"
  r=$?
  t1=$(date +%s.%N)
  awk -v n="$name" -v a="$t0" -v b="$t1" -v r="$r" 'BEGIN { printf "can_faults_in_vm: %s exit %d in %.1f s wall\n", n, r, b - a }'
  grep -E "^\s+\[(pass|FAIL)\]|unexplained detection|^    [a-z_]+ +can_" "$results/$name.stdout"
  [ "$r" = 0 ] || { rc=1; cat "$results/$name.stdout"; tail -20 "$results/$name.stderr"; }
done
exit "$rc"
