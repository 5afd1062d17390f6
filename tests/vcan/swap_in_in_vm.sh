#!/bin/bash
# The vcan tier's device checks, run where real SocketCAN exists (inside the VM: scripts/vcan-vm).
#   swap_in_in_vm.sh BUILD_DIR RESULTS_DIR
# 1. CiA 301 by hand: an emulated reaction wheel (hil-rw-driver alone on vcan0) driven by
#    can-utils' cansend and watched by candump - SDO uploads of 0x1000 and 0x1018 and an abort
#    for a missing object, NMT start / stop / reset node and the heartbeat states they give.
# 2. Swap-in: the skeleton scenario with wheel rw_y replaced by tests/vcan/foreign_wheel.py
#    (python3-can, CiA 402-style objects), booted, identified, configured, commanded and
#    monitored by the gateway from its profile alone; then `hil can sdo read` against it.
# Every check prints "check: [pass|FAIL] NAME: detail"; exit 1 when one failed, 3 when a tool
# is missing. Files: RESULTS/standalone.log (candump -L), RESULTS/swap-in.log, RESULTS/run/...
set -u
build=${1:?usage: swap_in_in_vm.sh BUILD_DIR RESULTS_DIR}
results=${2:?usage: swap_in_in_vm.sh BUILD_DIR RESULTS_DIR}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
iface=vcan0
rm -rf "$results"
mkdir -p "$results"
failures=0
check() {  # check NAME OK DETAIL
  if [ "$2" = 1 ]; then echo "check: [pass] $1: $3"; else echo "check: [FAIL] $1: $3"; failures=$((failures + 1)); fi
}
for tool in candump cansend /usr/bin/python3; do
  command -v "$tool" >/dev/null || { echo "swap_in: $tool not found" >&2; exit 3; }
done
/usr/bin/python3 -c "import can" 2>/dev/null || { echo "swap_in: python3-can is not installed" >&2; exit 3; }

# Waits up to $2 s for a candump -L line matching the regex $1 in file $3 after line $4.
wait_for() {
  local re=$1 secs=$2 file=$3 from=${4:-0} i
  for i in $(seq $((secs * 20))); do
    tail -n +"$((from + 1))" "$file" | grep -qE "$re" && return 0
    sleep 0.05
  done
  return 1
}
lines() { wc -l <"$1"; }

# --- 1. cansend drives an emulated device --------------------------------------------------
log=$results/standalone.log
candump -L "$iface" >"$log" 2>/dev/null &
dump=$!
sleep 0.3
"$build/bin/hil-rw-driver" --scenario "$root/config/scenarios/two_wheel_damping.yaml" --name rw-x \
  --can "socketcan:$iface" --domain 229 --out "$results/standalone" >"$results/standalone.stderr" 2>&1 &
dev=$!
wait_for ' 711#00$' 10 "$log"; check boot_up "$([ $? = 0 ] && echo 1)" "boot-up 711#00 after start"
wait_for ' 711#7F$' 3 "$log"; check heartbeat_pre_operational "$([ $? = 0 ] && echo 1)" "heartbeat 711#7F (pre-operational)"
n=$(lines "$log"); cansend "$iface" 611#4018100200000000
wait_for ' 591#4318100201000000$' 3 "$log" "$n"; check sdo_identity "$([ $? = 0 ] && echo 1)" "0x1018sub2 read: 591#4318100201000000 (product code 1)"
n=$(lines "$log"); cansend "$iface" 611#4000100000000000
wait_for ' 591#4300100000000100$' 3 "$log" "$n"; check sdo_device_type "$([ $? = 0 ] && echo 1)" "0x1000 read: 591#4300100000000100 (0x00010000 reaction wheel)"
n=$(lines "$log"); cansend "$iface" 611#4099990000000000
wait_for ' 591#8099990000000206$' 3 "$log" "$n"; check sdo_abort "$([ $? = 0 ] && echo 1)" "0x9999 read: abort 0x06020000 (object does not exist)"
n=$(lines "$log"); cansend "$iface" 000#0111
wait_for ' 711#05$' 3 "$log" "$n"; check nmt_start "$([ $? = 0 ] && echo 1)" "NMT start -> heartbeat 711#05"
n=$(lines "$log"); cansend "$iface" 000#0211
wait_for ' 711#04$' 3 "$log" "$n"; check nmt_stop "$([ $? = 0 ] && echo 1)" "NMT stop -> heartbeat 711#04"
n=$(lines "$log"); cansend "$iface" 611#4018100200000000; sleep 0.5
! tail -n +"$((n + 1))" "$log" | grep -q ' 591#'; check stopped_no_sdo "$([ $? = 0 ] && echo 1)" "stopped: SDO request not answered"
n=$(lines "$log"); cansend "$iface" 000#8111
wait_for ' 711#00$' 3 "$log" "$n"; check nmt_reset_node "$([ $? = 0 ] && echo 1)" "NMT reset node -> boot-up 711#00 again"
kill -TERM "$dev" 2>/dev/null; wait "$dev" 2>/dev/null
kill -INT "$dump" 2>/dev/null; wait "$dump" 2>/dev/null

# --- 2. a foreign device in the emulated wheel's place ---------------------------------------
log=$results/swap-in.log
candump -L "$iface" >"$log" 2>/dev/null &
dump=$!
sleep 0.3
# rw_y holds 0.8 N m s in a 0.02 kg m^2 rotor: 40 rad/s.
/usr/bin/python3 "$here/foreign_wheel.py" "$iface" 0x22 --inertia 0.02 --initial-speed 40 --period 0.1 \
  --log "$results/foreign.txt" 2>"$results/foreign.stderr" &
foreign=$!
wait_for ' 722#00$' 20 "$log"; check foreign_boot_up "$([ $? = 0 ] && echo 1)" "foreign device boot-up 722#00"
"$build/bin/hil" run "$here/data/two_wheel_swap_in.yaml" --can "socketcan:$iface" --out "$results/run" \
  --no-progress --no-plots >"$results/hil.stdout" 2>"$results/hil.stderr"
rc=$?
cat "$results/hil.stdout"
check swap_in_run_passed "$([ "$rc" = 0 ] && echo 1)" "hil run exit $rc"
sdo=$("$build/bin/hil" can sdo read 0x22 0x1018 2 --can "socketcan:$iface" 2>&1)
echo "$sdo"
echo "$sdo" | grep -q '0x00402001'; check hil_can_sdo_read "$([ $? = 0 ] && echo 1)" "hil can sdo read 0x22 0x1018 2: $sdo"
sdo=$("$build/bin/hil" can sdo read 0x22 0x1018 7 --can "socketcan:$iface" 2>&1); rc=$?
echo "$sdo"
[ "$rc" = 1 ] && echo "$sdo" | grep -q '0x06090011'; check hil_can_sdo_abort "$([ $? = 0 ] && echo 1)" "sub 7: exit $rc, $sdo"
kill -TERM "$foreign" 2>/dev/null; wait "$foreign" 2>/dev/null
kill -INT "$dump" 2>/dev/null; wait "$dump" 2>/dev/null
cat "$results/foreign.txt" 2>/dev/null
# The gateway's side of the exchange, on the wire: reset communication and start for node 0x22,
# its identity read, the heartbeat configured, and one RPDO1 (2 bytes) and TPDO1 (6 bytes) per SYNC.
syncs=$(grep -c ' 080#' "$log")
rpdo=$(grep -cE ' 222#[0-9A-F]{4}$' "$log")
tpdo=$(grep -cE ' 1A2#[0-9A-F]{12}$' "$log")
check foreign_nmt "$(grep -q ' 000#8222$' "$log" && grep -q ' 000#0122$' "$log" && echo 1)" "NMT reset communication 000#8222 and start 000#0122 on the wire"
check foreign_identity "$(grep -q ' 622#4018100100000000$' "$log" && grep -q ' 5A2#43181001BC0A0000$' "$log" && echo 1)" "0x1018sub1 read by the gateway, vendor 0x00000ABC answered"
check foreign_pdos "$([ "$syncs" -gt 900 ] && [ "$rpdo" = "$syncs" ] && [ "$tpdo" = "$syncs" ] && echo 1)" "$syncs SYNCs, $rpdo RPDO1 222#xxxx, $tpdo TPDO1 1A2#xxxxxxxxxxxx"
echo "swap_in: $failures failures"
[ "$failures" = 0 ]
