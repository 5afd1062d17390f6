# Configuration: scenario and spacecraft files (no DDS; the launcher and tests use it alone).
add_library(hil_config STATIC yaml_reader.cpp spacecraft.cpp scenario.cpp)
add_library(hil::config ALIAS hil_config)
target_include_directories(hil_config PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_config PUBLIC Eigen3::Eigen yaml-cpp)
hil_set_warnings(hil_config)

# What every node process shares: options, logging, stop signals, health, metrics file.
add_library(hil_node_runtime STATIC node_runtime.cpp)
add_library(hil::node_runtime ALIAS hil_node_runtime)
target_link_libraries(hil_node_runtime PUBLIC hil::config hil::bus_dds spdlog::spdlog
  nlohmann_json::nlohmann_json CLI11::CLI11)
hil_set_warnings(hil_node_runtime)

# The loop around every emulated CAN device's model (frames, SYNC numbering, truth).
add_library(hil_device_loop STATIC device_loop.cpp)
add_library(hil::device_loop ALIAS hil_device_loop)
target_link_libraries(hil_device_loop PUBLIC hil::node_runtime hil::bus_can hil::bus_devices)
hil_set_warnings(hil_device_loop)
