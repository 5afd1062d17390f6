# Device protocol semantics (manager layer): what each device's frames mean. No I/O.
add_library(hil_bus_devices STATIC reaction_wheel_pdo.cpp thruster_valve_pdo.cpp gimbal_pdo.cpp)
add_library(hil::bus_devices ALIAS hil_bus_devices)
target_include_directories(hil_bus_devices PUBLIC ${HIL_SOURCE_DIR})
hil_set_warnings(hil_bus_devices)
