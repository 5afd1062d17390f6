# Tests of the CAN transport (bus/can) and the hil-canbus node. One executable per unit.
function(hil_can_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE hil::bus_can GTest::gtest_main ${ARGN})
  hil_set_warnings(${name})
endfunction()

hil_can_test(test_frame)
hil_can_test(test_bus_load)
hil_can_test(test_channel)
hil_can_test(test_sim_bus)
hil_can_test(test_socketcan)
hil_can_test(test_fault_channel)
hil_can_test(test_redundant_channel)
hil_can_test(test_canbus_node nlohmann_json::nlohmann_json)
target_compile_definitions(test_canbus_node PRIVATE HIL_CANBUS_EXE="$<TARGET_FILE:hil-canbus>")
add_dependencies(test_canbus_node hil-canbus)

gtest_discover_tests(test_frame PROPERTIES LABELS unit)
gtest_discover_tests(test_bus_load PROPERTIES LABELS unit)
gtest_discover_tests(test_channel PROPERTIES LABELS unit)
gtest_discover_tests(test_sim_bus PROPERTIES LABELS unit)
gtest_discover_tests(test_canbus_node PROPERTIES LABELS unit)
gtest_discover_tests(test_fault_channel PROPERTIES LABELS unit)
gtest_discover_tests(test_redundant_channel PROPERTIES LABELS unit)
# Skipped without AF_CAN and vcan0 (they run natively where the kernel has vcan); the vcan tier
# runs the whole executable inside a VM as vcan.socketcan_channel (tests/vcan).
gtest_discover_tests(test_socketcan PROPERTIES LABELS unit)
