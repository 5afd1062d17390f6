#!/bin/bash
# The vcan tier's paper scenarios and redundant buses, run where real SocketCAN exists (inside
# the VM: scripts/vcan-vm).
#   papers_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...
# Each SCENARIO runs with --can socketcan:vcan0 into RESULTS/<scenario name>/; then the short
# skeleton on two redundant buses with bus B nominal (--can socketcan:vcan0 --can-b
# socketcan:vcan1) into RESULTS/bus_b/, watched by candump on both interfaces. Prints each
# run's wall time (run_scenarios.sh); exit 1 when a run failed, 3 for a missing tool or interface.
set -u
build=${1:?usage: papers_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...}
results=${2:?usage: papers_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...}
shift 2
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rm -rf "$results"
mkdir -p "$results"
for i in vcan0 vcan1; do ip link show "$i" >/dev/null 2>&1 || { echo "papers_in_vm: no $i" >&2; exit 3; }; done
command -v candump >/dev/null || { echo "papers_in_vm: candump not found" >&2; exit 3; }
. "$here/run_scenarios.sh"
rc=0
run_scenarios papers_in_vm "$build" "$results" 0 "$@" || rc=1
candump -L vcan0 >"$results/bus_b.vcan0.log" 2>/dev/null &
d0=$!
candump -L vcan1 >"$results/bus_b.vcan1.log" 2>/dev/null &
d1=$!
sleep 0.3
"$build/bin/hil" run "$root/tests/integration/data/short_damping_bus_b.yaml" --can socketcan:vcan0 \
  --can-b socketcan:vcan1 --out "$results/bus_b" --no-progress --no-plots >"$results/bus_b.stdout" 2>&1
r=$?
kill -INT "$d0" "$d1" 2>/dev/null
wait "$d0" "$d1" 2>/dev/null
echo "papers_in_vm: bus_b exit $r"
[ "$r" = 0 ] || { rc=1; cat "$results/bus_b.stdout"; }
exit "$rc"
