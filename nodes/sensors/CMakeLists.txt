add_executable(hil-sensors main.cpp sensor_faults.cpp)
target_link_libraries(hil-sensors PRIVATE hil::node_runtime)
hil_set_warnings(hil-sensors)
