add_executable(hil-sensors main.cpp)
target_link_libraries(hil-sensors PRIVATE hil::node_runtime)
hil_set_warnings(hil-sensors)
