# Emulated gimbal-motor device: device model (library) and the node.
add_library(hil_gimbal_driver STATIC gimbal_device.cpp)
add_library(hil::gimbal_driver ALIAS hil_gimbal_driver)
target_include_directories(hil_gimbal_driver PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_gimbal_driver PUBLIC hil::bus_devices)
hil_set_warnings(hil_gimbal_driver)

add_executable(hil-gimbal-driver main.cpp)
target_link_libraries(hil-gimbal-driver PRIVATE hil::gimbal_driver hil::device_loop)
hil_set_warnings(hil-gimbal-driver)
