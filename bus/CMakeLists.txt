add_subdirectory(can)
add_subdirectory(canopen)
add_subdirectory(dds)
