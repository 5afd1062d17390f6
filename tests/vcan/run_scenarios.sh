# Sourced by the VM scripts (papers_in_vm.sh, can_faults_in_vm.sh): runs each scenario file on
# socketcan:vcan0 into RESULTS/<scenario name>/ and prints its wall time.
#   run_scenarios TAG BUILD_DIR RESULTS_DIR SHOW_CRITERIA SCENARIO...
# SHOW_CRITERIA 1 prints each run's criteria lines and fault rows too. Returns 1 when a run
# failed (its stdout and the end of its stderr printed). Each run may take 900 s of wall time:
# under TCG a lockstep run is slower than real time (gou_li_tracking's 70 s of sim take about
# 180 s), beyond `hil run`'s default limit of 120 s + 2 x the duration.
run_scenarios() {
  local tag=$1 build=$2 results=$3 show=$4
  shift 4
  local rc=0 scenario name t0 t1 r
  for scenario in "$@"; do
    name=$(basename "$scenario" .yaml)
    t0=$(date +%s.%N)
    "$build/bin/hil" run "$scenario" --can socketcan:vcan0 --out "$results/$name" --no-progress --no-plots \
      --timeout 900 \
      >"$results/$name.stdout" 2>"$results/$name.stderr"
    r=$?
    t1=$(date +%s.%N)
    awk -v t="$tag" -v n="$name" -v a="$t0" -v b="$t1" -v r="$r" \
      'BEGIN { printf "%s: %s exit %d in %.1f s wall\n", t, n, r, b - a }'
    if [ "$show" = 1 ]; then
      grep -E "^\s+\[(pass|FAIL)\]|unexplained detection|^    [a-z_]+ +can_" "$results/$name.stdout"
    fi
    [ "$r" = 0 ] || { rc=1; cat "$results/$name.stdout"; tail -20 "$results/$name.stderr"; }
  done
  return "$rc"
}
