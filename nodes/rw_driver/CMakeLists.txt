# Emulated reaction-wheel device: device model (library, tested alone) and the node.

# The reaction-wheel device model on the CANopen stack: drive (torque / speed mode, limits, lag),
# rotor losses, tachometer, thermal model, EMCY. The NodeApplication of the device's canopen::Node.
add_library(hil_rw_model STATIC reaction_wheel_model.cpp reaction_wheel_model.hpp)
add_library(hil::rw_model ALIAS hil_rw_model)
target_include_directories(hil_rw_model PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_rw_model PUBLIC hil::bus_canopen hil::config)
hil_set_warnings(hil_rw_model)

add_executable(hil-rw-driver main.cpp)
target_link_libraries(hil-rw-driver PRIVATE hil::rw_model hil::canopen_device hil::truth_follower)
hil_set_warnings(hil-rw-driver)
