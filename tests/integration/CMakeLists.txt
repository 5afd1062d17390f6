# End-to-end: `hil run` as a process tree on a real DDS domain and CAN bus.
add_executable(test_hil_run test_hil_run.cpp)
target_link_libraries(test_hil_run PRIVATE hil::test_support hil::bus_dds nlohmann_json::nlohmann_json)
target_compile_definitions(test_hil_run PRIVATE HIL_EXE="$<TARGET_FILE:hil>")
add_dependencies(test_hil_run hil)
hil_set_warnings(test_hil_run)
gtest_discover_tests(test_hil_run PROPERTIES LABELS integration TIMEOUT 300)
