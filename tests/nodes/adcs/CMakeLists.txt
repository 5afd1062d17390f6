add_executable(test_damping_law test_damping_law.cpp)
target_link_libraries(test_damping_law PRIVATE hil::adcs hil::dynamics hil::test_support)
hil_set_warnings(test_damping_law)
gtest_discover_tests(test_damping_law PROPERTIES LABELS unit)
