# Seed 001 (Zhang & Hao) control laws: each law alone, then closed loops against the
# hil::dynamics gyrostat. closed_loop.hpp is the shared plant harness.
set(HIL_ZH_TESTS
  test_jet_selection
  test_in_plane_rotation
  test_jet_alignment
  test_jet_firing
  test_maneuver
  test_controller)
foreach(t IN LISTS HIL_ZH_TESTS)
  add_executable(zh_${t} ${t}.cpp)
  target_link_libraries(zh_${t} PRIVATE hil::adcs_zhang_hao hil::dynamics hil::test_support)
  hil_set_warnings(zh_${t})
  gtest_discover_tests(zh_${t} PROPERTIES LABELS unit)
endforeach()

# Separate executable: it replaces the global operator new to count allocations.
add_executable(zh_test_noalloc test_noalloc.cpp)
target_link_libraries(zh_test_noalloc PRIVATE hil::adcs_zhang_hao hil::dynamics hil::test_support hil::test_alloc_counter)
hil_set_warnings(zh_test_noalloc)
gtest_discover_tests(zh_test_noalloc PROPERTIES LABELS unit)
