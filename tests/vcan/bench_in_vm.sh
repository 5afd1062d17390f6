#!/bin/bash
# The vcan tier's bench, run where real SocketCAN exists (inside the VM: scripts/vcan-vm).
#   bench_in_vm.sh BUILD_DIR RESULTS_DIR [SCENARIO]
# Runs `hil run SCENARIO --can socketcan:vcan0` while independent tools watch vcan0:
#   dumpcap  -> RESULTS/vcan0.pcapng     (for tshark's CANopen dissector: judge_capture.sh)
#   candump  -> RESULTS/vcan0.log        (candump -L log lines, for the load cross-check)
#   canbusload vcan0@1000000 -> RESULTS/canbusload.txt (can-utils' own load figures)
# and, once the devices are running, cansend injects malformed RPDOs (wrong length: 1 byte
# instead of 8) for each device, listed in RESULTS/injected.txt. The run's out dir is
# RESULTS/run. Exit status: hil run's (0 = scenario passed), or 3 when a watcher failed.
# The ctest entries of tests/vcan judge the files afterwards, on the host.
set -u

build=${1:?usage: bench_in_vm.sh BUILD_DIR RESULTS_DIR [SCENARIO]}
results=${2:?usage: bench_in_vm.sh BUILD_DIR RESULTS_DIR [SCENARIO]}
here=$(cd "$(dirname "$0")" && pwd)
scenario=${3:-$here/../../config/scenarios/two_wheel_damping.yaml}
iface=vcan0
bitrate=1000000
# Malformed RPDOs to inject (cansend syntax); the devices must reject them and keep running.
inject=("211#00" "212#0102")
inject_after_syncs=50  # inject once this many SYNCs were seen: the devices are running

rm -rf "$results"
mkdir -p "$results"
cd "$results" || exit 3
log() { echo "bench_in_vm: $*" >&2; }

for tool in dumpcap candump cansend canbusload; do
  command -v "$tool" >/dev/null || { log "$tool not found (can-utils, tshark packages)"; exit 3; }
done
ip link show "$iface" >/dev/null 2>&1 || { log "no $iface here"; exit 3; }

pids=()
stop_watchers() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  pids=()
}
trap stop_watchers EXIT

dumpcap -q -i "$iface" -w "$results/vcan0.pcapng" 2>"$results/dumpcap.err" &
pids+=($!)
candump -L "$iface" >"$results/vcan0.log" 2>"$results/candump.err" &
pids+=($!)
canbusload "$iface@$bitrate" >"$results/canbusload.txt" 2>"$results/canbusload.err" &
pids+=($!)
for _ in $(seq 100); do
  grep -q "Capturing on" "$results/dumpcap.err" 2>/dev/null && break
  sleep 0.1
done
grep -q "Capturing on" "$results/dumpcap.err" || { log "dumpcap did not start:"; cat "$results/dumpcap.err" >&2; exit 3; }
sleep 0.3  # candump and canbusload have bound their sockets by now (they start in ms)

# The malformed RPDOs are real faults on the bus: the gateway reports each device's EMCY
# 0x8210 as a detection no scenario fault explains. So the run's scenario expects exactly
# those two instead of none (no_false_alarm), from a copy beside the results.
scenario_dir=$(cd "$(dirname "$scenario")" && pwd)
sed -e "s#^spacecraft: \([^/].*\)#spacecraft: $scenario_dir/\1#" \
    -e "s#^\( *\)- {name: no_false_alarm, .*#\1- {name: malformed_rpdos_reported, metric: fault_detections_unexpected, op: \">=\", limit: ${#inject[@]}}\n\1- {name: nothing_else_reported, metric: fault_detections_unexpected, op: \"<=\", limit: ${#inject[@]}}#" \
    "$scenario" >"$results/scenario.yaml"
scenario=$results/scenario.yaml

t0=$(date +%s.%N)
"$build/bin/hil" run "$scenario" --can "socketcan:$iface" --out "$results/run" --no-progress \
  >"$results/hil.stdout" 2>"$results/hil.stderr" &
hil_pid=$!

# Inject while the devices run: after N SYNCs on the wire, well before the run ends.
injected=0
while kill -0 "$hil_pid" 2>/dev/null; do
  n=$(grep -c " 080#" "$results/vcan0.log" 2>/dev/null || true)
  if [ "${n:-0}" -ge "$inject_after_syncs" ]; then
    for f in "${inject[@]}"; do
      cansend "$iface" "$f" && echo "$f" >>"$results/injected.txt"
    done
    injected=1
    break
  fi
  sleep 0.05
done
wait "$hil_pid"
rc=$?
t1=$(date +%s.%N)
sleep 1.3  # canbusload prints once a second: let it print the last interval
stop_watchers
trap - EXIT

awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f\n", b - a }' >"$results/hil_wall_s.txt"
echo "$rc" >"$results/hil.rc"
cat "$results/hil.stdout"
[ "$injected" = 1 ] || { log "the run ended before $inject_after_syncs SYNCs: nothing injected"; exit 3; }
[ -s "$results/vcan0.pcapng" ] || { log "empty capture"; exit 3; }
exit "$rc"
