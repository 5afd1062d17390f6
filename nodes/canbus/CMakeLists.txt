# hil-canbus: server of one userspace CAN bus (sim:NAME).
add_executable(hil-canbus main.cpp)
target_link_libraries(hil-canbus PRIVATE hil::bus_can CLI11::CLI11 nlohmann_json::nlohmann_json)
hil_set_warnings(hil-canbus)
