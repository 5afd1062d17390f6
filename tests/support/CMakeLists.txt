# Shared test helpers (header-only) and the hil_add_test() function used by every test folder.
add_library(hil_test_support INTERFACE)
add_library(hil::test_support ALIAS hil_test_support)
target_include_directories(hil_test_support INTERFACE ${HIL_SOURCE_DIR})
target_compile_definitions(hil_test_support INTERFACE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
target_link_libraries(hil_test_support INTERFACE GTest::gtest_main)

# Counting global operator new for "no allocation after set-up" tests.
add_library(hil_test_alloc_counter STATIC alloc_counter.cpp)
add_library(hil::test_alloc_counter ALIAS hil_test_alloc_counter)
target_include_directories(hil_test_alloc_counter PUBLIC ${HIL_SOURCE_DIR})
