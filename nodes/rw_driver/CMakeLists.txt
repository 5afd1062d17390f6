# Emulated reaction-wheel device: device model (library, tested alone) and the node.
add_library(hil_rw_driver STATIC reaction_wheel_device.cpp)
add_library(hil::rw_driver ALIAS hil_rw_driver)
target_include_directories(hil_rw_driver PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_rw_driver PUBLIC hil::bus_devices)
hil_set_warnings(hil_rw_driver)

add_executable(hil-rw-driver main.cpp)
target_link_libraries(hil-rw-driver PRIVATE hil::rw_driver hil::device_loop)
hil_set_warnings(hil-rw-driver)
