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
