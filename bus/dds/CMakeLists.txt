# hil::bus_dds -- C++ owners over Cyclone DDS's C API and the spacecraft bus topics.
# The generated IDL code (hil_msgs_idl) is linked PRIVATE: only topics.cpp sees it.
add_library(hil_bus_dds STATIC
  dds.cpp
  security.cpp
  topics.cpp
)
add_library(hil::bus_dds ALIAS hil_bus_dds)
target_include_directories(hil_bus_dds PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_bus_dds
  PUBLIC CycloneDDS::ddsc
  PRIVATE hil_msgs_idl
)
hil_set_warnings(hil_bus_dds)
