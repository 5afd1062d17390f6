# CAN gateway: device bridges (profile-driven PDO mapping) and the master link (library, tested
# alone), and the node.
add_library(hil_gateway STATIC device_bridge.cpp master_link.cpp)
add_library(hil::gateway ALIAS hil_gateway)
target_include_directories(hil_gateway PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_gateway PUBLIC hil::config hil::bus_canopen hil::bus_can)
hil_set_warnings(hil_gateway)

add_executable(hil-can-gateway main.cpp)
target_link_libraries(hil-can-gateway PRIVATE hil::gateway hil::node_runtime Threads::Threads)
hil_set_warnings(hil-can-gateway)
