# Flight software: control laws (library, tested alone) and the hil-adcs node.
add_library(hil_adcs STATIC damping_law.cpp wheel_fdir.cpp jet_fdir.cpp)
add_library(hil::adcs ALIAS hil_adcs)
target_include_directories(hil_adcs PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_adcs PUBLIC Eigen3::Eigen)
hil_set_warnings(hil_adcs)

# The law factory: builds the scenario's law from configuration (what the node runs).
add_library(hil_adcs_laws STATIC law_factory.cpp)
add_library(hil::adcs_laws ALIAS hil_adcs_laws)
target_link_libraries(hil_adcs_laws PUBLIC hil::adcs hil::adcs_zhang_hao hil::adcs_gou_li hil::config)
hil_set_warnings(hil_adcs_laws)

add_executable(hil-adcs main.cpp)
target_link_libraries(hil-adcs PRIVATE hil::adcs_laws hil::node_runtime)
hil_set_warnings(hil-adcs)

# Seed 001 (Zhang & Hao) and seed 000 (Gou & Li) control laws, one library each.
add_subdirectory(zhang_hao)
add_subdirectory(gou_li)

# Sensor fault detection (gyro, star tracker): passive, part of the flight software library.
target_sources(hil_adcs PRIVATE sensor_monitor.cpp)
