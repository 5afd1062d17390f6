# Emulated gimbal drive: the device model on the CANopen stack (NodeApplication of the node built
# from config/devices/gimbal_motor.eds) and its params loader, tested alone; and the node.
add_library(hil_gimbal_model STATIC gimbal_model.cpp gimbal_model.hpp)
add_library(hil::gimbal_model ALIAS hil_gimbal_model)
target_include_directories(hil_gimbal_model PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_gimbal_model PUBLIC hil::bus_canopen hil::config)
hil_set_warnings(hil_gimbal_model)

add_executable(hil-gimbal-driver main.cpp)
target_link_libraries(hil-gimbal-driver PRIVATE hil::gimbal_model hil::canopen_device hil::truth_follower)
hil_set_warnings(hil-gimbal-driver)
