add_executable(test_gyrostat test_gyrostat.cpp)
target_link_libraries(test_gyrostat PRIVATE hil::dynamics hil::test_support)
hil_set_warnings(test_gyrostat)
gtest_discover_tests(test_gyrostat PROPERTIES LABELS unit)
