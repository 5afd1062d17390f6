# Every shipped scenario through the whole process stack: `hil run` exits 0 only when all of the
# scenario's pass criteria hold and every node exited 0. One DDS domain per scenario so they can
# run in parallel; runs land in <build>/scenario-runs/NAME (summary.json, plots, logs).
set(HIL_SCENARIOS
  two_wheel_damping
  zhang_hao_damping
  zhang_hao_damping_6jet
  zhang_hao_yaw90
  gou_li_tracking_no_ff
)
set(domain 60)
foreach(s IN LISTS HIL_SCENARIOS)
  add_test(NAME scenario.${s}
    COMMAND hil run ${HIL_SOURCE_DIR}/config/scenarios/${s}.yaml
            --out ${CMAKE_BINARY_DIR}/scenario-runs/${s} --domain ${domain} --no-progress)
  set_tests_properties(scenario.${s} PROPERTIES LABELS scenario TIMEOUT 600)
  math(EXPR domain "${domain} + 1")
endforeach()

# Fault-injection scenarios (config/scenarios/faults/): each passes only when its fault was
# injected and detected as its criteria say.
set(HIL_FAULT_SCENARIOS
  valve_stuck_open
  wheel_faults
  wheel_degradations
  can_frame_faults
  can_frame_faults_realtime
  can_bus_off
  process_kill_restart
  process_kill_lockstep
  process_hang
  gyro_faults
  star_tracker_blinding
  wheel_failures_to_underactuated
  gimbal_jammed
  gimbal_jammed_silent
  valve_stuck_open_isolated
  valve_leak
  valve_faults_six_jet
  dds_cutoff
  dds_cutoff_lockstep
  can_bus_loss
  can_error_frames
  gimbal_encoder_glitch
)
foreach(s IN LISTS HIL_FAULT_SCENARIOS)
  add_test(NAME scenario.faults.${s}
    COMMAND hil run ${HIL_SOURCE_DIR}/config/scenarios/faults/${s}.yaml
            --out ${CMAKE_BINARY_DIR}/scenario-runs/faults/${s} --domain ${domain} --no-progress)
  set_tests_properties(scenario.faults.${s} PROPERTIES LABELS "scenario;faults" TIMEOUT 600)
  math(EXPR domain "${domain} + 1")
endforeach()

# The fuel comparison of seed 001: six jets against the single jet after both runs.
add_test(NAME scenario.zhang_hao_fuel_ratio
  COMMAND hil compare ${CMAKE_BINARY_DIR}/scenario-runs/zhang_hao_damping
          ${CMAKE_BINARY_DIR}/scenario-runs/zhang_hao_damping_6jet
          --plot ${CMAKE_BINARY_DIR}/scenario-runs/zhang_hao_jet_impulse.png)
set_tests_properties(scenario.zhang_hao_fuel_ratio PROPERTIES LABELS scenario
  DEPENDS "scenario.zhang_hao_damping;scenario.zhang_hao_damping_6jet"
  PASS_REGULAR_EXPRESSION "fuel ratio zhang_hao_damping_6jet / zhang_hao_damping")

# Seed 000 with feedforward, its summary naming the feedforward's gain against the PID-only run.
add_test(NAME scenario.gou_li_tracking
  COMMAND hil run ${HIL_SOURCE_DIR}/config/scenarios/gou_li_tracking.yaml
          --out ${CMAKE_BINARY_DIR}/scenario-runs/gou_li_tracking --domain ${domain} --no-progress
          --baseline ${CMAKE_BINARY_DIR}/scenario-runs/gou_li_tracking_no_ff)
set_tests_properties(scenario.gou_li_tracking PROPERTIES LABELS scenario TIMEOUT 600
  DEPENDS scenario.gou_li_tracking_no_ff
  PASS_REGULAR_EXPRESSION "against gou_li_tracking_no_ff: max_tracking_error_deg")
set_tests_properties(scenario.gou_li_tracking PROPERTIES FAIL_REGULAR_EXPRESSION "FAILED")

# The feedforward's gain of seed 000: tracking errors without it over errors with it.
add_test(NAME scenario.gou_li_feedforward_gain
  COMMAND hil compare ${CMAKE_BINARY_DIR}/scenario-runs/gou_li_tracking
          ${CMAKE_BINARY_DIR}/scenario-runs/gou_li_tracking_no_ff)
set_tests_properties(scenario.gou_li_feedforward_gain PROPERTIES LABELS scenario
  DEPENDS "scenario.gou_li_tracking;scenario.gou_li_tracking_no_ff"
  PASS_REGULAR_EXPRESSION "max_tracking_error_deg ratio gou_li_tracking_no_ff / gou_li_tracking")

# A DDS cut-off in lockstep stops sim time and nothing else: dds_cutoff_lockstep's plant
# trajectory must be bit-identical to the same scenario without its fault (generated here from
# it: the faults block and the fault criteria dropped).
file(READ ${HIL_SOURCE_DIR}/config/scenarios/faults/dds_cutoff_lockstep.yaml cutoff_text)
string(REGEX REPLACE "\nfaults:\n(  - [^\n]*\n)+" "\n" cutoff_text "${cutoff_text}")
string(REGEX REPLACE "  - .name: (injected|detected|detected_within_1s|liveliness_lost|no_unexplained_alarm),[^\n]*\n" ""
       cutoff_text "${cutoff_text}")
string(REPLACE "../../spacecraft/" "${HIL_SOURCE_DIR}/config/spacecraft/" cutoff_text "${cutoff_text}")
string(REPLACE "scenario: dds_cutoff_lockstep" "scenario: dds_cutoff_lockstep_nominal" cutoff_text "${cutoff_text}")
file(WRITE ${CMAKE_BINARY_DIR}/scenario-runs/dds_cutoff_lockstep_nominal.yaml "${cutoff_text}")
math(EXPR domain "${domain} + 1")
add_test(NAME scenario.faults.dds_cutoff_lockstep_nominal
  COMMAND hil run ${CMAKE_BINARY_DIR}/scenario-runs/dds_cutoff_lockstep_nominal.yaml
          --out ${CMAKE_BINARY_DIR}/scenario-runs/faults/dds_cutoff_lockstep_nominal --domain ${domain}
          --no-progress --no-plots)
set_tests_properties(scenario.faults.dds_cutoff_lockstep_nominal PROPERTIES LABELS "scenario;faults" TIMEOUT 600)
add_test(NAME scenario.faults.dds_cutoff_lockstep_changes_nothing
  COMMAND ${CMAKE_COMMAND} -E compare_files
          ${CMAKE_BINARY_DIR}/scenario-runs/faults/dds_cutoff_lockstep/truth.csv
          ${CMAKE_BINARY_DIR}/scenario-runs/faults/dds_cutoff_lockstep_nominal/truth.csv)
set_tests_properties(scenario.faults.dds_cutoff_lockstep_changes_nothing PROPERTIES LABELS "scenario;faults"
  DEPENDS "scenario.faults.dds_cutoff_lockstep;scenario.faults.dds_cutoff_lockstep_nominal")
