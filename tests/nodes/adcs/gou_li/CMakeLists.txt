# Seed 000 (Gou & Li): one executable per unit.
foreach(unit three_body_model slew_profile pid_feedforward)
  add_executable(test_gou_li_${unit} test_${unit}.cpp)
  target_link_libraries(test_gou_li_${unit} PRIVATE hil::adcs_gou_li hil::test_support)
  hil_set_warnings(test_gou_li_${unit})
  gtest_discover_tests(test_gou_li_${unit} PROPERTIES LABELS unit)
endforeach()
