# The MCAP writer and linear reader: round trips, cut and SIGKILLed files, corruption, garbage.
add_executable(test_mcap test_mcap.cpp)
target_link_libraries(test_mcap PRIVATE hil::record hil::test_support)
hil_set_warnings(test_mcap)
gtest_discover_tests(test_mcap PROPERTIES LABELS unit)

# The same files read by the reference reader (@mcap/core in tests/js): a missing node or
# tests/js/node_modules fails the test (run `npm ci --prefix tests/js`), it is not skipped.
add_executable(mcap_sample mcap_sample.cpp)
target_link_libraries(mcap_sample PRIVATE hil::record)
hil_set_warnings(mcap_sample)
find_program(HIL_NODE NAMES node nodejs)
add_test(NAME mcap_reference_reader
         COMMAND ${CMAKE_COMMAND} -DSAMPLE=$<TARGET_FILE:mcap_sample> -DNODE=${HIL_NODE}
                 -DJS_DIR=${HIL_SOURCE_DIR}/tests/js -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/mcap_reference
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check.cmake)
set_tests_properties(mcap_reference_reader PROPERTIES LABELS unit)
