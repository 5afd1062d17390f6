#!/bin/bash
# Judges a capture of the bench's CAN traffic with an independent decoder: tshark's CANopen
# dissector (Wireshark's packet-canopen.c), not the testbed's own code.
#   judge_capture.sh --capture FILE.pcapng --scenario FILE.yaml [--injected FILE] [--check NAME]
# --capture   pcapng written by dumpcap on a SocketCAN interface (link type SocketCAN)
# --scenario  the scenario that ran: the SYNC count expected is duration_s * control_rate_hz + 1
#             (ticks 0..N), the devices are its rw-driver node ids (params: node_id)
# --injected  cansend lines injected during the run (e.g. "211#00"); they must be in the
#             capture, and are left out of the traffic checks
# --check     run only the named check (see `checks` below); default: all
# Prints one line per check and exits 1 if any failed, 2 for bad usage or a missing tool.
#
# The exchange expected of the gateway (NMT master) and each device: NMT reset communication
# then start, boot-up and operational heartbeats, SDO reads of the identity and the profile's SDO
# configuration each answered without abort, one RPDO1 before every SYNC and one TPDO1 after
# it, and EMCYs only as the answer to the injected malformed RPDOs (0x8210 and its reset).
set -u

capture=
scenario=
injected=
only=
while [ $# -gt 0 ]; do
  case "$1" in
    --capture) capture=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --injected) injected=$2; shift 2 ;;
    --check) only=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "judge_capture: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -n "$capture" ] && [ -n "$scenario" ] || { echo "judge_capture: --capture and --scenario are required" >&2; exit 2; }
command -v tshark >/dev/null || { echo "judge_capture: tshark not found (apt-get install tshark)" >&2; exit 2; }
[ -s "$capture" ] || { echo "judge_capture: no capture at $capture (did the bench run?)" >&2; exit 2; }

# --- what the scenario says ------------------------------------------------------------------
yaml_number() {  # first "key: number" in the scenario
  awk -v k="$1" '$1 == k":" { gsub(/[^0-9.]/, "", $2); print $2; exit }' "$scenario"
}
duration=$(yaml_number duration_s)
rate=$(yaml_number control_rate_hz)
expect_syncs=$(awk -v d="$duration" -v r="$rate" 'BEGIN { printf "%d", d * r + 1 }')
# rw-driver node ids, e.g. "params: {wheel: rw_x, node_id: 0x11}"
node_ids=$(grep -E 'type: *rw-driver' "$scenario" | grep -oE 'node_id: *(0x[0-9A-Fa-f]+|[0-9]+)' |
  awk '{ print $2 }' | while read -r n; do printf '%d\n' "$n"; done | sort -n | tr '\n' ' ')
[ -n "$node_ids" ] || { echo "judge_capture: no rw-driver node_id in $scenario" >&2; exit 2; }

# --- the decoder's view: one line per frame ---------------------------------------------------
# number|protocols|can.id|xtd|rtr|len|Info|sync counter|pdo bytes|malformed|expert severity|
# nmt command|nmt node|heartbeat state|sdo index|sdo sub|sdo abort code|emcy code
fields=$(mktemp)
trap 'rm -f "$fields"' EXIT
tshark_fields() {
  tshark -r "$capture" -d "can.subdissector,canopen" -T fields -E separator='|' \
    -e frame.number -e frame.protocols -e can.id -e can.flags.xtd -e can.flags.rtr -e can.len \
    -e _ws.col.Info -e canopen.sync.counter -e canopen.pdo.data.bytes -e _ws.malformed \
    -e _ws.expert.severity -e canopen.nmt_ctrl.cd -e canopen.nmt_ctrl.node_id \
    -e canopen.nmt_guard.state -e canopen.sdo.main_idx -e canopen.sdo.sub_idx \
    -e canopen.sdo.abort_code -e canopen.em.err_code 2>/dev/null
}
tshark_fields >"$fields" || { echo "judge_capture: tshark could not read $capture" >&2; exit 2; }

# Frame numbers of the injected frames: the first capture frame matching each cansend line
# (standard identifier, data as hex).
injected_numbers=
if [ -n "$injected" ] && [ -s "$injected" ]; then
  # "211#00" -> "211#00=529" (awk has no portable hex parsing)
  list=$(while read -r l; do [ -n "$l" ] && printf '%s=%d ' "$l" "0x${l%%#*}"; done <"$injected")
  injected_numbers=$(awk -F'|' -v list="$list" '
    BEGIN { n = split(list, want, " ")
            for (i = 1; i <= n; i++) { split(want[i], q, "="); split(q[1], p, "#"); want[i] = q[1]
                                       id[i] = q[2] + 0; data[i] = tolower(p[2]) } }
    { for (i = 1; i <= n; i++) if (!done[i] && $3 == id[i] && $9 == data[i] && $4 == 0) { done[i] = 1; print $1; break } }
    END { for (i = 1; i <= n; i++) if (!done[i]) print "missing:" want[i] }' "$fields" | tr '\n' ' ')
fi

failures=0
report() {  # report NAME OK DETAIL
  if [ "$2" = 1 ]; then echo "judge: [pass] $1: $3"; else echo "judge: [FAIL] $1: $3"; failures=$((failures + 1)); fi
}
# The traffic, injected frames left out.
traffic() { awk -F'|' -v skip=" $injected_numbers " 'index(skip, " " $1 " ") == 0' "$fields"; }

# --- checks ---------------------------------------------------------------------------------
check_decoded_as_canopen() {
  local total bad
  total=$(wc -l <"$fields")
  bad=$(awk -F'|' '$2 != "can:canopen"' "$fields" | wc -l)
  report decoded_as_canopen "$([ "$total" -gt 0 ] && [ "$bad" = 0 ] && echo 1)" \
    "$total frames, $bad not dissected as CAN/CANopen"
}

check_no_malformed() {
  local bad
  bad=$(awk -F'|' '$10 != "" || $11 != ""' "$fields" | head -n 3 | cut -d'|' -f1,7 | tr '\n' ';')
  report no_malformed_frames "$([ -z "$bad" ] && echo 1)" "${bad:-no malformed frame, no expert info}"
}

check_cob_ids() {
  # Required: NMT, SYNC, and per device RPDO1, TPDO1, SDO both ways, heartbeat. Allowed besides:
  # its EMCY and TPDO2 (event-driven status).
  local want allowed got extra missing
  want=$( { printf '0\n128\n'; for n in $node_ids; do
            printf '%d\n' $((0x180 + n)) $((0x200 + n)) $((0x580 + n)) $((0x600 + n)) $((0x700 + n)); done; } |
    sort -n | tr '\n' ' ')
  allowed=" $want $(for n in $node_ids; do printf '%d %d ' $((0x80 + n)) $((0x280 + n)); done)"
  got=$(traffic | awk -F'|' '{ print $3 + 0 }' | sort -n | uniq | tr '\n' ' ')
  extra=$(for i in $got; do case "$allowed" in *" $i "*) ;; *) printf '0x%03X ' "$i" ;; esac; done)
  missing=$(for i in $want; do case " $got " in *" $i "*) ;; *) printf '0x%03X ' "$i" ;; esac; done)
  report cob_ids "$([ -z "$extra" ] && [ -z "$missing" ] && echo 1)" \
    "COB-IDs seen: $(for i in $got; do printf '0x%03X ' "$i"; done)(missing: ${missing:-none}; unexpected: ${extra:-none})"
}

check_sync() {
  local out
  out=$(traffic | awk -F'|' -v expect="$expect_syncs" '
    $3 == 128 { n++
      if ($7 !~ /^SYNC/ || $6 != 1 || $5 != 0) bad++
      c = $8 + 0; want = (n - 1) % 240 + 1  # CiA 301 synchronous counter, 1..240
      if (c != want) badc++ }
    END { printf "%d %d %d", n, bad, badc }')
  read -r n bad badc <<<"$out"
  report sync "$([ "$n" = "$expect_syncs" ] && [ "$bad" = 0 ] && [ "$badc" = 0 ] && echo 1)" \
    "$n SYNC frames (expected $expect_syncs), $bad not SYNC with 1 counter byte, $badc counters out of sequence 1..240"
}

check_pdos() {
  local n ok=1 detail=
  for n in $node_ids; do
    local rpdo=$((0x200 + n)) tpdo=$((0x180 + n)) out
    out=$(traffic | awk -F'|' -v r="$rpdo" -v t="$tpdo" '
      $3 == r { nr++; if ($7 != "PDO1 (rx)" || $6 != 8) badr++ }
      $3 == t { nt++; if ($7 != "PDO1 (tx)" || $6 != 8) badt++ }
      END { printf "%d %d %d %d", nr, badr, nt, badt }')
    read -r nr badr nt badt <<<"$out"
    [ "$nr" = "$expect_syncs" ] && [ "$nt" = "$expect_syncs" ] && [ "$badr" = 0 ] && [ "$badt" = 0 ] || ok=
    detail+=$(printf 'node 0x%02X: %d RPDO1 0x%03X, %d TPDO1 0x%03X (%d/%d not PDO1 of 8 bytes); ' \
      "$n" "$nr" "$rpdo" "$nt" "$tpdo" "$badr" "$badt")
  done
  report pdo_traffic "$ok" "${detail}expected $expect_syncs each"
}

# The protocol: each device's RPDO1 comes before the SYNC it is applied at, exactly one per SYNC.
check_pdo_cycle() {
  local n ok=1 detail=
  for n in $node_ids; do
    local rpdo=$((0x200 + n)) order
    order=$(traffic | awk -F'|' -v r="$rpdo" '
      $3 == r { pending++ }
      $3 == 128 { if (pending != 1) order++; pending = 0 }
      END { printf "%d", order }')
    [ "$order" = 0 ] || ok=
    detail+=$(printf 'node 0x%02X: %d SYNCs without exactly one RPDO1 before; ' "$n" "$order")
  done
  report pdo_cycle "$ok" "${detail%; }"
}

check_injected() {
  if [ -z "$injected" ]; then report injected_frames 1 "none injected"; return; fi
  local missing found count
  missing=$(echo "$injected_numbers" | tr ' ' '\n' | sed -n 's/^missing://p' | tr '\n' ' ')
  found=$(echo "$injected_numbers" | tr ' ' '\n' | grep -E '^[0-9]+$' | tr '\n' ' ')
  count=$(grep -c . "$injected")
  report injected_frames "$([ -z "$missing" ] && [ "$count" -gt 0 ] && echo 1)" \
    "$count injected, in the capture as frames ${found:-none}${missing:+; not in the capture: $missing}"
}

# NMT (CiA 301 7.2.8.3.1): the master resets each device's communication, then starts it; no
# other command.
check_nmt() {
  local n ok=1 detail= out
  for n in $node_ids; do
    out=$(traffic | awk -F'|' -v node="$n" '
      $3 == 0 { if ($13 + 0 != node) next
                if ($12 == "0x82" && !start) reset++
                else if ($12 == "0x01" && reset) start++
                else other++ }
      END { printf "%d %d %d", reset, start, other }')
    read -r reset start other <<<"$out"
    [ "$reset" -ge 1 ] && [ "$start" = 1 ] && [ "$other" = 0 ] || ok=
    detail+=$(printf 'node 0x%02X: %d reset communication, then %d start, %d other; ' "$n" "$reset" "$start" "$other")
  done
  report nmt "$ok" "${detail%; }"
}

# Heartbeat (0x700 + id): a boot-up (state 0x00) after the reset, then operational (0x05)
# heartbeats; pre-operational (0x7F) only before the start.
check_heartbeat() {
  local n ok=1 detail= out
  for n in $node_ids; do
    out=$(traffic | awk -F'|' -v id=$((0x700 + n)) '
      $3 == id { if ($14 == "0x00") boot++; else if ($14 == "0x05") op++; else if ($14 == "0x7f") pre++; else other++ }
      END { printf "%d %d %d %d", boot, op, pre, other }')
    read -r boot op pre other <<<"$out"
    [ "$boot" -ge 1 ] && [ "$op" -ge 1 ] && [ "$other" = 0 ] || ok=
    detail+=$(printf 'node 0x%02X: %d boot-up, %d operational, %d pre-operational, %d other; ' "$n" "$boot" "$op" "$pre" "$other")
  done
  report heartbeat "$ok" "${detail%; }"
}

# SDO (0x600 + id requests, 0x580 + id answers): the identity read (0x1018 sub 1..3) and the
# profile's configuration, every request answered, no abort.
check_sdo() {
  local n ok=1 detail= out
  for n in $node_ids; do
    out=$(traffic | awk -F'|' -v rq=$((0x600 + n)) -v rs=$((0x580 + n)) '
      $3 == rq { req++; if ($15 == "0x1018") ident++ }
      $3 == rs { ans++; if ($17 != "") abort++ }
      END { printf "%d %d %d %d", req, ans, ident, abort }')
    read -r req ans ident abort <<<"$out"
    [ "$req" -ge 3 ] && [ "$req" = "$ans" ] && [ "$ident" -ge 2 ] && [ "$abort" = 0 ] || ok=
    detail+=$(printf 'node 0x%02X: %d requests (%d of 0x1018), %d answers, %d aborts; ' "$n" "$req" "$ident" "$ans" "$abort")
  done
  report sdo "$ok" "${detail%; }"
}

# EMCY (0x080 + id): only 0x8210 (RPDO shorter than its mapping: the injected frames) and the
# error reset 0x0000, only from devices that were sent a malformed RPDO.
check_emcy() {
  local allowed="" n out
  for l in $( [ -n "$injected" ] && cat "$injected"); do allowed+=" $((0x${l%%#*} - 0x200 + 0x80))"; done
  out=$(traffic | awk -F'|' -v allowed="$allowed " '
    $3 >= 129 && $3 <= 255 { n++; if (index(allowed, " " $3 " ") == 0) stranger++
                             if ($18 == "0x8210") short++; else if ($18 != "0x0000") other++ }
    END { printf "%d %d %d %d", n, short, other, stranger }')
  read -r n short other stranger <<<"$out"
  local want=0
  [ -n "$allowed" ] && want=1
  report emcy "$([ "$other" = 0 ] && [ "$stranger" = 0 ] && { [ "$want" = 0 ] || [ "$short" -ge 1 ]; } && echo 1)" \
    "$n EMCY frames: $short 0x8210 (RPDO too short), $other other codes, $stranger from devices not sent a malformed RPDO"
}

checks=(decoded_as_canopen no_malformed cob_ids sync pdos pdo_cycle injected nmt heartbeat sdo emcy)
ran=0
for c in "${checks[@]}"; do
  if [ -z "$only" ] || [ "$only" = "$c" ]; then
    "check_$c"
    ran=$((ran + 1))
  fi
done
[ "$ran" -gt 0 ] || { echo "judge_capture: no check named '$only' (${checks[*]})" >&2; exit 2; }
echo "judge: $ran checks, $failures failures"
[ "$failures" = 0 ]
