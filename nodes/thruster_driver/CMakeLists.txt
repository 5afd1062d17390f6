# Emulated thruster-valve device: device model (library, tested alone) and the node.

# The thruster-valve bank model on the CANopen stack: valve timing, thrust build-up and tail,
# blow-down feed, propellant, latch valve, fault injection and detection, EMCY. The
# NodeApplication of the device's canopen::Node (config/devices/thruster_valve.eds).
add_library(hil_valve_model STATIC valve_model.cpp valve_model.hpp)
add_library(hil::valve_model ALIAS hil_valve_model)
target_include_directories(hil_valve_model PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_valve_model PUBLIC hil::bus_canopen hil::config)
hil_set_warnings(hil_valve_model)

add_executable(hil-thruster-driver main.cpp)
target_link_libraries(hil-thruster-driver PRIVATE hil::valve_model hil::canopen_device)
hil_set_warnings(hil-thruster-driver)
