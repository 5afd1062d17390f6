# The valve-bank model on the CANopen stack (hil::valve_model), through a Node from the EDS.
add_executable(test_valve_model test_valve_model.cpp)
target_link_libraries(test_valve_model PRIVATE hil::valve_model hil::test_support
  hil::test_alloc_counter)
hil_set_warnings(test_valve_model)
gtest_discover_tests(test_valve_model PROPERTIES LABELS unit)
