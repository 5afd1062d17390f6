# The vcan tier (ctest -L vcan): the SocketCAN code path on a real kernel. Where this machine's
# kernel has no vcan, scripts/vcan-vm boots Debian's kernel under qemu (TCG) for each VM entry;
# where it has, the same commands run natively. See docs/vcan.md.
#
#   vcan.socketcan_channel         test_socketcan in the VM (HIL_REQUIRE_VCAN=1: no skips)
#   vcan.bench                     hil run --can socketcan:vcan0 in the VM, watched by dumpcap,
#                                  candump and canbusload, malformed RPDOs injected by cansend
#   vcan.bench_userspace_reference the same scenario on the userspace bus, on the host
#   vcan.capture_judged_by_tshark  tshark's CANopen dissector on the bench's capture
#   vcan.bench_*                   the bench's results against the reference (test_vcan_results)
#   vcan.devices_and_swap_in, vcan.papers_and_bus_b, vcan.can_fault_scenarios: see below
# Two VM boots for the bench, one for each later VM entry; the entries that read results
# depend on them through fixtures, and a VM entry runs alone (RUN_SERIAL: TCG is CPU-bound;
# sharing the two cores with the suite's scenarios made the emulated runs miss their
# wall-clock limits and device boot-up timeouts).
option(HIL_VCAN_TIER "Register the vcan tier's tests (they boot a VM where the kernel lacks vcan)" ON)

add_executable(test_vcan_results test_vcan_results.cpp)
target_link_libraries(test_vcan_results PRIVATE hil::bus_can hil::test_support
                                                nlohmann_json::nlohmann_json)
hil_set_warnings(test_vcan_results)

if(NOT HIL_VCAN_TIER)
  return()
endif()

set(vcan_vm ${HIL_SOURCE_DIR}/scripts/vcan-vm)
set(vcan_results ${CMAKE_BINARY_DIR}/vcan-results)
set(vcan_scenario ${HIL_SOURCE_DIR}/config/scenarios/two_wheel_damping.yaml)
set(vcan_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})

add_test(NAME vcan.socketcan_channel
  COMMAND ${vcan_vm} --build-dir ${CMAKE_BINARY_DIR} --timeout 300 --
          env HIL_REQUIRE_VCAN=1 $<TARGET_FILE:test_socketcan>)
set_tests_properties(vcan.socketcan_channel PROPERTIES
  LABELS vcan TIMEOUT 600 RESOURCE_LOCK vcan_vm RUN_SERIAL TRUE)

add_test(NAME vcan.bench
  COMMAND ${vcan_vm} --build-dir ${CMAKE_BINARY_DIR} --share ${vcan_results} --timeout 900 --
          ${CMAKE_CURRENT_SOURCE_DIR}/bench_in_vm.sh ${CMAKE_BINARY_DIR} ${vcan_results}/bench
          ${vcan_scenario})
set_tests_properties(vcan.bench PROPERTIES
  LABELS vcan TIMEOUT 1200 RESOURCE_LOCK vcan_vm RUN_SERIAL TRUE FIXTURES_SETUP vcan_bench)

# On the host: the userspace bus (explicit sim: bus, so a host with vcan0 still uses it), on a
# DDS domain of its own.
add_test(NAME vcan.bench_userspace_reference
  COMMAND ${vcan_bin}/hil run ${vcan_scenario} --can sim:hil-vcan-reference --domain 231
          --out ${vcan_results}/userspace --no-progress)
set_tests_properties(vcan.bench_userspace_reference PROPERTIES
  LABELS vcan TIMEOUT 300 FIXTURES_SETUP vcan_reference)

add_test(NAME vcan.capture_judged_by_tshark
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/judge_capture.sh
          --capture ${vcan_results}/bench/vcan0.pcapng --scenario ${vcan_scenario}
          --injected ${vcan_results}/bench/injected.txt)
set_tests_properties(vcan.capture_judged_by_tshark PROPERTIES
  LABELS vcan TIMEOUT 120 FIXTURES_REQUIRED vcan_bench)

foreach(pair
    "bench_passed_on_socketcan:BenchPassedOnSocketCan"
    "bench_matches_userspace:BenchMetricsMatchTheUserspaceBusRun"
    "bench_malformed_rpdo_rejected:MalformedRpdosAreRejectedAndTheDevicesKeepRunning"
    "bench_bus_load_matches_canbusload:BusLoadAgreesWithCanbusloadAndTheUserspaceBus")
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 name)
  list(GET pair 1 gtest)
  add_test(NAME vcan.${name} COMMAND test_vcan_results --gtest_filter=VcanResults.${gtest})
  set_tests_properties(vcan.${name} PROPERTIES
    LABELS vcan TIMEOUT 60 ENVIRONMENT HIL_VCAN_RESULTS=${vcan_results}
    FIXTURES_REQUIRED "vcan_bench;vcan_reference")
endforeach()

# Devices on real SocketCAN: an emulated wheel driven by cansend (NMT, SDO, heartbeat), and a
# foreign CANopen wheel (python3-can) swapped in by configuration (tests/vcan/swap_in_in_vm.sh).
add_test(NAME vcan.devices_and_swap_in
  COMMAND ${vcan_vm} --build-dir ${CMAKE_BINARY_DIR} --share ${vcan_results} --timeout 900 --
          ${CMAKE_CURRENT_SOURCE_DIR}/swap_in_in_vm.sh ${CMAKE_BINARY_DIR} ${vcan_results}/swap-in)
set_tests_properties(vcan.devices_and_swap_in PROPERTIES
  LABELS vcan TIMEOUT 1200 RESOURCE_LOCK vcan_vm RUN_SERIAL TRUE)

# The papers' scenarios on vcan0, each against the same scenario on the userspace bus (on the
# host), and the redundant buses A/B on vcan0/vcan1 with bus B nominal. zhang_hao_damping (2000 s
# of sim) stays out of the VM: about 7 min under TCG; the other Zhang-Hao scenarios cover its
# jets and wheels.
set(vcan_papers gou_li_tracking zhang_hao_damping_6jet zhang_hao_yaw90)
set(vcan_paper_files)
foreach(p ${vcan_papers})
  list(APPEND vcan_paper_files ${HIL_SOURCE_DIR}/config/scenarios/${p}.yaml)
endforeach()
add_test(NAME vcan.papers_and_bus_b
  COMMAND ${vcan_vm} --build-dir ${CMAKE_BINARY_DIR} --share ${vcan_results} --timeout 1500 --
          ${CMAKE_CURRENT_SOURCE_DIR}/papers_in_vm.sh ${CMAKE_BINARY_DIR} ${vcan_results}/papers
          ${vcan_paper_files})
set_tests_properties(vcan.papers_and_bus_b PROPERTIES
  LABELS vcan TIMEOUT 1800 RESOURCE_LOCK vcan_vm RUN_SERIAL TRUE FIXTURES_SETUP vcan_papers)
# The CAN fault scenarios on vcan0 (issue: the CAN ones also in the vcan tier): frame drop and
# corruption through the fault layer on a SocketCAN channel, a device's bus-off, a babbling node,
# error frames driving a device error passive and bus-off, and the loss of bus A (vcan0 set
# down) with the switch to bus B (vcan1).
set(vcan_can_fault_files)
foreach(p can_frame_faults can_bus_off can_bus_loss can_error_frames)
  list(APPEND vcan_can_fault_files ${HIL_SOURCE_DIR}/config/scenarios/faults/${p}.yaml)
endforeach()
add_test(NAME vcan.can_fault_scenarios
  COMMAND ${vcan_vm} --build-dir ${CMAKE_BINARY_DIR} --share ${vcan_results} --timeout 1200 --
          ${CMAKE_CURRENT_SOURCE_DIR}/can_faults_in_vm.sh ${CMAKE_BINARY_DIR} ${vcan_results}/can-faults
          ${vcan_can_fault_files})
set_tests_properties(vcan.can_fault_scenarios PROPERTIES LABELS vcan TIMEOUT 1500 RESOURCE_LOCK vcan_vm RUN_SERIAL TRUE)

set(domain 220)
foreach(p ${vcan_papers})
  add_test(NAME vcan.${p}_userspace_reference
    COMMAND ${vcan_bin}/hil run ${HIL_SOURCE_DIR}/config/scenarios/${p}.yaml --can sim:hil-vcan-ref-${p}
            --domain ${domain} --out ${vcan_results}/papers-userspace/${p} --no-progress --no-plots)
  set_tests_properties(vcan.${p}_userspace_reference PROPERTIES
    LABELS vcan TIMEOUT 600 FIXTURES_SETUP vcan_papers_reference)
  math(EXPR domain "${domain} + 1")
endforeach()
foreach(pair
    "papers_match_userspace:PapersOnSocketCanMatchTheUserspaceBusRuns"
    "bus_b_nominal_on_vcan1:BusBNominalCarriesTheTrafficBusAHeartbeats")
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 name)
  list(GET pair 1 gtest)
  add_test(NAME vcan.${name} COMMAND test_vcan_results --gtest_filter=VcanResults.${gtest})
  string(REPLACE ";" "," papers_env "${vcan_papers}")
  set_tests_properties(vcan.${name} PROPERTIES
    LABELS vcan TIMEOUT 60 ENVIRONMENT "HIL_VCAN_RESULTS=${vcan_results};HIL_VCAN_PAPERS=${papers_env}"
    FIXTURES_REQUIRED "vcan_papers;vcan_papers_reference")
endforeach()
