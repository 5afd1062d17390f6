# Gimbal motor device model tests.
add_executable(test_gimbal_model test_gimbal_model.cpp)
target_link_libraries(test_gimbal_model PRIVATE hil::gimbal_model hil::test_support
  hil::test_alloc_counter)
hil_set_warnings(test_gimbal_model)
gtest_discover_tests(test_gimbal_model PROPERTIES LABELS unit)
