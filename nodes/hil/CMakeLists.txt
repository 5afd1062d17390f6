# Process supervision for the launcher (spawn, supervise, stop child processes).
add_library(hil_supervisor STATIC supervisor.cpp)
add_library(hil::supervisor ALIAS hil_supervisor)
target_include_directories(hil_supervisor PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_supervisor PUBLIC spdlog::spdlog Threads::Threads)
hil_set_warnings(hil_supervisor)

# The launcher: scenario runs (library, so tests can call it) and the `hil` command.
add_library(hil_launcher STATIC run_scenario.cpp compare.cpp can_tool.cpp bench.cpp fault_tool.cpp
  fault_report.cpp monitor.cpp report.cpp)
add_library(hil::launcher ALIAS hil_launcher)
target_link_libraries(hil_launcher PUBLIC hil::supervisor hil::config hil::adcs_laws hil::bus_can hil::bus_dds hil::gateway hil::node_runtime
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
  hil-thruster-driver hil-gimbal-driver hil-canbus)
