# Emulated thruster-valve device: device model (library, tested alone) and the node.
add_library(hil_thruster_driver STATIC valve_device.cpp)
add_library(hil::thruster_driver ALIAS hil_thruster_driver)
target_include_directories(hil_thruster_driver PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_thruster_driver PUBLIC hil::bus_devices)
hil_set_warnings(hil_thruster_driver)

add_executable(hil-thruster-driver main.cpp)
target_link_libraries(hil-thruster-driver PRIVATE hil::thruster_driver hil::device_loop)
hil_set_warnings(hil-thruster-driver)
