# CANopen (CiA 301) protocol stack, passive: object dictionary, NMT, heartbeat, SYNC, PDO, SDO
# server and client, EMCY, EDS (CiA 306) parser; Node (slave) and Master helpers. No I/O.
add_library(hil_bus_canopen STATIC
  eds.cpp
  eds.hpp
  emcy.cpp
  emcy.hpp
  heartbeat.cpp
  heartbeat.hpp
  master.cpp
  master.hpp
  nmt.cpp
  nmt.hpp
  node.cpp
  node.hpp
  object_dictionary.cpp
  object_dictionary.hpp
  pdo.cpp
  pdo.hpp
  pdo_layout.cpp
  pdo_layout.hpp
  queue.hpp
  sdo.hpp
  sdo_client.cpp
  sdo_server.cpp
  sync.cpp
  sync.hpp
  types.cpp
  types.hpp)
add_library(hil::bus_canopen ALIAS hil_bus_canopen)
target_include_directories(hil_bus_canopen PUBLIC ${HIL_SOURCE_DIR})
hil_set_warnings(hil_bus_canopen)
