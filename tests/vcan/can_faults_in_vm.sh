#!/bin/bash
# The CAN fault scenarios on real SocketCAN (inside the VM: scripts/vcan-vm): the fault layer
# (bus/can/fault_channel.hpp) over a SocketCAN channel, a device's bus-off and a babbling node on
# vcan0, error frames, the loss of vcan0 with the switch to vcan1, each scenario's own criteria
# (detections, latencies, no unexplained alarm) as its verdict.
#   can_faults_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...
# Each SCENARIO runs with --can socketcan:vcan0 into RESULTS/<scenario name>/. Prints each run's
# wall time; exit 1 when a run failed, 3 for a missing interface.
set -u
build=${1:?usage: can_faults_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...}
results=${2:?usage: can_faults_in_vm.sh BUILD_DIR RESULTS_DIR SCENARIO...}
shift 2
rm -rf "$results"
mkdir -p "$results"
for i in vcan0 vcan1; do ip link show "$i" >/dev/null 2>&1 || { echo "can_faults_in_vm: no $i" >&2; exit 3; }; done
. "$(cd "$(dirname "$0")" && pwd)/run_scenarios.sh"
run_scenarios can_faults_in_vm "$build" "$results" 1 "$@"
