add_executable(test_scenario test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE hil::config hil::test_support)
hil_set_warnings(test_scenario)
gtest_discover_tests(test_scenario PROPERTIES LABELS unit)
