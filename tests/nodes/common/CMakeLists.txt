add_executable(test_scenario test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE hil::config hil::test_support)
hil_set_warnings(test_scenario)
gtest_discover_tests(test_scenario PROPERTIES LABELS unit)

add_executable(test_loop_timing test_loop_timing.cpp)
target_link_libraries(test_loop_timing PRIVATE hil::node_runtime hil::test_support hil::test_alloc_counter)
hil_set_warnings(test_loop_timing)
gtest_discover_tests(test_loop_timing PROPERTIES LABELS unit)

add_executable(test_heap_watch test_heap_watch.cpp)
target_link_libraries(test_heap_watch PRIVATE hil::node_runtime hil::test_support)
hil_set_warnings(test_heap_watch)
gtest_discover_tests(test_heap_watch PROPERTIES LABELS unit)

add_executable(test_stream_watch test_stream_watch.cpp)
target_link_libraries(test_stream_watch PRIVATE hil::node_runtime hil::test_support)
hil_set_warnings(test_stream_watch)
gtest_discover_tests(test_stream_watch PROPERTIES LABELS unit)

add_executable(test_deployment test_deployment.cpp)
target_link_libraries(test_deployment PRIVATE hil::config hil::test_support)
hil_set_warnings(test_deployment)
gtest_discover_tests(test_deployment PROPERTIES LABELS unit)
