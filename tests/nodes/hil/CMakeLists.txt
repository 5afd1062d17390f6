add_executable(test_supervisor test_supervisor.cpp)
target_link_libraries(test_supervisor PRIVATE hil::supervisor GTest::gtest_main)
hil_set_warnings(test_supervisor)
gtest_discover_tests(test_supervisor PROPERTIES LABELS unit TIMEOUT 30)
