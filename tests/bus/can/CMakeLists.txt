# Tests of the CAN transport (bus/can) and the hil-canbus node. One executable per unit.
function(hil_can_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE hil::bus_can GTest::gtest_main ${ARGN})
  hil_set_warnings(${name})
endfunction()

hil_can_test(test_frame)
hil_can_test(test_channel)
hil_can_test(test_sim_bus)
hil_can_test(test_socketcan)
hil_can_test(test_canbus_node nlohmann_json::nlohmann_json)
target_compile_definitions(test_canbus_node PRIVATE HIL_CANBUS_EXE="$<TARGET_FILE:hil-canbus>")
add_dependencies(test_canbus_node hil-canbus)

gtest_discover_tests(test_frame PROPERTIES LABELS unit)
gtest_discover_tests(test_channel PROPERTIES LABELS unit)
gtest_discover_tests(test_sim_bus PROPERTIES LABELS unit)
gtest_discover_tests(test_canbus_node PROPERTIES LABELS unit)
# Skipped without AF_CAN and vcan0; the vcan tier runs them (ctest -L vcan) in a VM.
# gtest_discover_tests cannot pass a list-valued LABELS, so the labels are set by a CTest
# include file that runs after the discovered tests are defined.
gtest_discover_tests(test_socketcan)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_socketcan_labels.cmake
  "foreach(t IN LISTS test_socketcan_TESTS)\n"
  "  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"unit;vcan\")\n"
  "endforeach()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
  ${CMAKE_CURRENT_BINARY_DIR}/test_socketcan_labels.cmake)
