# Tests of the CANopen stack (bus/canopen). One executable per unit, label unit.
function(hil_canopen_test name)
  add_executable(${name} ${name}.cpp canopen_test_util.hpp)
  target_link_libraries(${name} PRIVATE hil::bus_canopen hil::test_support ${ARGN})
  hil_set_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS unit)
endfunction()

hil_canopen_test(test_od)
hil_canopen_test(test_nmt)
hil_canopen_test(test_heartbeat)
hil_canopen_test(test_sync)
hil_canopen_test(test_sdo)
hil_canopen_test(test_pdo)
hil_canopen_test(test_emcy)
hil_canopen_test(test_eds)
hil_canopen_test(test_node)
hil_canopen_test(test_master)

# The device EDS files load in a standard tool (python `canopen` under the system Python);
# the test reports itself skipped when the package is not installed.
find_program(HIL_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HIL_SYSTEM_PYTHON3)
  add_test(NAME canopen_eds_python_canopen
    COMMAND ${HIL_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/eds_load_python.py
            ${HIL_SOURCE_DIR}/config/devices)
  set_tests_properties(canopen_eds_python_canopen PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
endif()
target_link_libraries(test_node PRIVATE hil::test_alloc_counter)
