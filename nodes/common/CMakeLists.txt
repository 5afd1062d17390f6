# Configuration: scenario and spacecraft files (no DDS; the launcher and tests use it alone).
add_library(hil_config STATIC yaml_reader.cpp spacecraft.cpp scenario.cpp deployment.cpp device_profile.cpp faults.cpp
  faults_device.cpp faults_can.cpp faults_sensor.cpp faults_process.cpp)
add_library(hil::config ALIAS hil_config)
target_include_directories(hil_config PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_config PUBLIC Eigen3::Eigen yaml-cpp hil::bus_canopen)
# Where the standard device profiles live when HIL_CONFIG_DIR is not set.
target_compile_definitions(hil_config PRIVATE HIL_SOURCE_CONFIG_DIR="${HIL_SOURCE_DIR}/config")
hil_set_warnings(hil_config)

# What every node process shares: options, logging, stop signals, health, metrics file.
add_library(hil_node_runtime STATIC node_runtime.cpp realtime.cpp heap_watch.cpp timing_report.cpp
  stream_watch.cpp)
add_library(hil::node_runtime ALIAS hil_node_runtime)
target_link_libraries(hil_node_runtime PUBLIC hil::config hil::bus_dds spdlog::spdlog
  nlohmann_json::nlohmann_json CLI11::CLI11)
hil_set_warnings(hil_node_runtime)

# The plant's truth as an emulated device's sensors see it.
add_library(hil_truth_follower STATIC truth_follower.cpp)
add_library(hil::truth_follower ALIAS hil_truth_follower)
target_link_libraries(hil_truth_follower PUBLIC hil::node_runtime)
hil_set_warnings(hil_truth_follower)

# The process runtime of every emulated CANopen device (node from EDS + device model).
add_library(hil_canopen_device STATIC canopen_device.cpp)
add_library(hil::canopen_device ALIAS hil_canopen_device)
target_link_libraries(hil_canopen_device PUBLIC hil::node_runtime hil::bus_can hil::bus_canopen)
hil_set_warnings(hil_canopen_device)
