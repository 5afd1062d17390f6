add_executable(hil-can-gateway main.cpp)
target_link_libraries(hil-can-gateway PRIVATE hil::bus_can hil::bus_devices hil::node_runtime
  Threads::Threads)
hil_set_warnings(hil-can-gateway)
