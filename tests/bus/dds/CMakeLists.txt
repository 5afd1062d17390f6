# Tests of hil::bus_dds on a real (loopback-only) Cyclone domain.
add_executable(test_bus_dds dds_test.cpp)
target_link_libraries(test_bus_dds PRIVATE hil::bus_dds GTest::gtest_main Threads::Threads)
target_compile_definitions(test_bus_dds PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_set_warnings(test_bus_dds)
gtest_discover_tests(test_bus_dds PROPERTIES LABELS unit TIMEOUT 30)

# Separate executable: it replaces the global operator new to count allocations.
add_executable(test_bus_dds_noalloc noalloc_test.cpp)
target_link_libraries(test_bus_dds_noalloc PRIVATE hil::bus_dds hil::test_alloc_counter GTest::gtest_main)
hil_set_warnings(test_bus_dds_noalloc)
gtest_discover_tests(test_bus_dds_noalloc PROPERTIES LABELS unit TIMEOUT 30)
