add_executable(test_supervisor test_supervisor.cpp)
target_link_libraries(test_supervisor PRIVATE hil::supervisor GTest::gtest_main)
hil_set_warnings(test_supervisor)
gtest_discover_tests(test_supervisor PROPERTIES LABELS unit TIMEOUT 30)

add_executable(test_fault_report test_fault_report.cpp)
target_link_libraries(test_fault_report PRIVATE hil::launcher hil::test_support)
hil_set_warnings(test_fault_report)
gtest_discover_tests(test_fault_report PROPERTIES LABELS unit TIMEOUT 30)

add_executable(test_report test_report.cpp)
target_link_libraries(test_report PRIVATE hil::launcher hil::test_support)
hil_set_warnings(test_report)
gtest_discover_tests(test_report PROPERTIES LABELS unit TIMEOUT 30)
