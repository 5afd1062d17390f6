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

# DDS Security tests (label "security"): real secured Cyclone domains (ids 180..189) with the
# certificates and signed documents that scripts/dds-security makes at test start. Every
# participant is its own process (test_bus_dds_security_peer), so each has its own identity.
add_executable(test_bus_dds_security_peer security_peer.cpp)
target_link_libraries(test_bus_dds_security_peer PRIVATE hil::bus_dds Threads::Threads)
hil_set_warnings(test_bus_dds_security_peer)

add_executable(test_bus_dds_security security_test.cpp)
target_link_libraries(test_bus_dds_security PRIVATE hil::bus_dds GTest::gtest_main Threads::Threads)
target_compile_definitions(test_bus_dds_security PRIVATE
  HIL_SOURCE_DIR="${HIL_SOURCE_DIR}"
  HIL_SECURITY_PEER="$<TARGET_FILE:test_bus_dds_security_peer>")
add_dependencies(test_bus_dds_security test_bus_dds_security_peer)
hil_set_warnings(test_bus_dds_security)
gtest_discover_tests(test_bus_dds_security PROPERTIES LABELS security TIMEOUT 60)
