# The gateway's profile-driven PDO mapping against real CANopen nodes built from the EDS files.
add_executable(test_device_bridge test_device_bridge.cpp)
target_link_libraries(test_device_bridge PRIVATE hil::gateway hil::test_support)
target_compile_definitions(test_device_bridge PRIVATE HIL_DEVICES_DIR="${HIL_SOURCE_DIR}/config/devices")
hil_set_warnings(test_device_bridge)
gtest_discover_tests(test_device_bridge PROPERTIES LABELS unit)

# telemetry_late: lateness judged against the other devices' answers to the same SYNC.
add_executable(test_answer_lateness test_answer_lateness.cpp)
target_link_libraries(test_answer_lateness PRIVATE hil::gateway hil::test_support)
hil_set_warnings(test_answer_lateness)
gtest_discover_tests(test_answer_lateness PROPERTIES LABELS unit)
