# CAN transport: one Channel interface, real SocketCAN and the userspace bus (sim).
add_library(hil_bus_can STATIC
  bus_load.hpp
  channel.cpp
  channel.hpp
  clock.hpp
  fault_channel.cpp
  fault_channel.hpp
  frame.cpp
  frame.hpp
  metered_channel.cpp
  metered_channel.hpp
  redundant_channel.cpp
  redundant_channel.hpp
  sim_bus.cpp
  sim_bus.hpp
  socketcan_channel.cpp
  socketcan_channel.hpp
  unique_fd.hpp)
add_library(hil::bus_can ALIAS hil_bus_can)
target_include_directories(hil_bus_can PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_bus_can PUBLIC spdlog::spdlog Threads::Threads)
hil_set_warnings(hil_bus_can)
