# End-to-end: `hil run` as a process tree on a real DDS domain and CAN bus.
add_executable(test_hil_run test_hil_run.cpp)
target_link_libraries(test_hil_run PRIVATE hil::test_support hil::bus_dds nlohmann_json::nlohmann_json)
target_compile_definitions(test_hil_run PRIVATE HIL_EXE="$<TARGET_FILE:hil>")
add_dependencies(test_hil_run hil)
hil_set_warnings(test_hil_run)
gtest_discover_tests(test_hil_run PROPERTIES LABELS integration TIMEOUT 300)

# Cyclone DDS's own threads under real time: SCHED_FIFO when permitted, the fall-back when not,
# and a real-time `hil run` whose nodes' Cyclone threads run SCHED_FIFO.
add_executable(test_dds_threads test_dds_threads.cpp)
target_link_libraries(test_dds_threads PRIVATE hil::test_support hil::bus_dds nlohmann_json::nlohmann_json)
target_compile_definitions(test_dds_threads PRIVATE HIL_EXE="$<TARGET_FILE:hil>")
add_dependencies(test_dds_threads hil)
hil_set_warnings(test_dds_threads)
gtest_discover_tests(test_dds_threads PROPERTIES LABELS integration TIMEOUT 300)

# `hil monitor` against a running bench and with nothing running; the run's report.html.
add_executable(test_monitor test_monitor.cpp)
target_link_libraries(test_monitor PRIVATE hil::test_support nlohmann_json::nlohmann_json)
target_compile_definitions(test_monitor PRIVATE HIL_EXE="$<TARGET_FILE:hil>")
add_dependencies(test_monitor hil)
hil_set_warnings(test_monitor)
gtest_discover_tests(test_monitor PROPERTIES LABELS integration TIMEOUT 300)

# Secure mode end to end: a bench with DDS Security, and tools with and without the right
# certificate (label security).
add_executable(test_secure_run test_secure_run.cpp)
target_link_libraries(test_secure_run PRIVATE hil::test_support nlohmann_json::nlohmann_json)
target_compile_definitions(test_secure_run PRIVATE HIL_EXE="$<TARGET_FILE:hil>")
add_dependencies(test_secure_run hil)
hil_set_warnings(test_secure_run)
gtest_discover_tests(test_secure_run PROPERTIES LABELS security TIMEOUT 300)

# `hil monitor web`: the dashboard's server alone (unit), and its page in Debian's chromium
# (tests/js/dashboard_check.mjs, playwright-core) against a running bench (browser). The browser
# test fails, saying to run ./scripts/bootstrap.sh test, when chromium or tests/js/node_modules
# is missing.
find_program(HIL_NODE_EXE node)
add_executable(test_dashboard test_dashboard.cpp)
target_link_libraries(test_dashboard PRIVATE hil::test_support hil::launcher nlohmann_json::nlohmann_json)
target_compile_definitions(test_dashboard PRIVATE HIL_EXE="$<TARGET_FILE:hil>" HIL_NODE_EXE="${HIL_NODE_EXE}")
add_dependencies(test_dashboard hil)
hil_set_warnings(test_dashboard)
gtest_discover_tests(test_dashboard TEST_FILTER "DashboardUnit.*" PROPERTIES LABELS unit)
gtest_discover_tests(test_dashboard TEST_FILTER "DashboardBrowser.*" PROPERTIES LABELS browser TIMEOUT 300)

# The recorder: a whole run recorded without loss and read back (MCAP reference reader, CSV), a
# recorder killed with SIGKILL, a recorder that falls behind.
add_executable(test_recorder test_recorder.cpp)
target_link_libraries(test_recorder PRIVATE hil::test_support hil::bus_dds hil::bus_can hil::record nlohmann_json::nlohmann_json)
target_compile_definitions(test_recorder PRIVATE HIL_EXE="$<TARGET_FILE:hil>" RECORDER_EXE="$<TARGET_FILE:hil-recorder>"
  CANBUS_EXE="$<TARGET_FILE:hil-canbus>")
add_dependencies(test_recorder hil hil-recorder)
hil_set_warnings(test_recorder)
gtest_discover_tests(test_recorder PROPERTIES LABELS integration TIMEOUT 300)
