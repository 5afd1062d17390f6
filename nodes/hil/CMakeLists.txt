# Process supervision for the launcher (spawn, supervise, stop child processes).
add_library(hil_supervisor STATIC supervisor.cpp)
add_library(hil::supervisor ALIAS hil_supervisor)
target_include_directories(hil_supervisor PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_supervisor PUBLIC spdlog::spdlog Threads::Threads)
hil_set_warnings(hil_supervisor)

# The launcher: scenario runs (library, so tests can call it) and the `hil` command.
add_library(hil_launcher STATIC run_scenario.cpp compare.cpp can_tool.cpp bench.cpp fault_tool.cpp
  fault_report.cpp monitor.cpp report.cpp dashboard.cpp record_tool.cpp replay.cpp)
add_library(hil::launcher ALIAS hil_launcher)
# `hil monitor web` (dashboard.cpp): Debian's cpp-httplib, a compiled library whose pkg-config
# file carries the feature macros its ABI was built with; without pkg-config, the same by hand.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
endif()
if(TARGET PkgConfig::HTTPLIB)
  target_link_libraries(hil_launcher PUBLIC PkgConfig::HTTPLIB)
else()
  find_path(HTTPLIB_INCLUDE_DIR httplib.h)
  find_library(HTTPLIB_LIBRARY cpp-httplib)
  if(NOT HTTPLIB_INCLUDE_DIR OR NOT HTTPLIB_LIBRARY)
    message(FATAL_ERROR "cpp-httplib not found (needed by `hil monitor web`): install libcpp-httplib-dev "
                        "(./scripts/bootstrap.sh build does)")
  endif()
  target_compile_definitions(hil_launcher PUBLIC CPPHTTPLIB_OPENSSL_SUPPORT CPPHTTPLIB_ZLIB_SUPPORT
                                                 CPPHTTPLIB_BROTLI_SUPPORT)
  target_include_directories(hil_launcher SYSTEM PUBLIC ${HTTPLIB_INCLUDE_DIR})
  target_link_libraries(hil_launcher PUBLIC ${HTTPLIB_LIBRARY} Threads::Threads)
endif()
# The dashboard page, embedded as a raw string literal (re-generated when the page changes).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_page.html HIL_DASHBOARD_PAGE)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/nodes/hil/dashboard_page.inc
  CONTENT "// Generated from nodes/hil/dashboard_page.html by nodes/hil/CMakeLists.txt: do not edit.\n#pragma once\ninline constexpr const char* kDashboardPage = R\"HILPAGE(@HIL_DASHBOARD_PAGE@)HILPAGE\";\n" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_page.html)
target_include_directories(hil_launcher PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hil_launcher PUBLIC hil::record hil::supervisor hil::config hil::adcs_laws hil::bus_can hil::bus_dds hil::gateway hil::node_runtime
  nlohmann_json::nlohmann_json spdlog::spdlog)
target_compile_definitions(hil_launcher PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_set_warnings(hil_launcher)

add_executable(hil main.cpp)
target_link_libraries(hil PRIVATE hil::launcher CLI11::CLI11)
hil_set_warnings(hil)
# GCC 12 sees a null dereference inside CLI11's own CLI::detail::split once it is inlined into
# this file's many options (a false positive in the library, not in this code).
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
# `hil run` finds the node executables beside itself.
add_dependencies(hil hil-dynamics hil-sensors hil-adcs hil-can-gateway hil-rw-driver
  hil-thruster-driver hil-gimbal-driver hil-canbus hil-recorder)
