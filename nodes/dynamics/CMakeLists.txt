# General rigid multibody plant (own library).
add_subdirectory(multibody)

# Plant dynamics: the gyrostat model (library, tested alone) and the hil-dynamics node.
add_library(hil_dynamics STATIC gyrostat.cpp)
add_library(hil::dynamics ALIAS hil_dynamics)
target_include_directories(hil_dynamics PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_dynamics PUBLIC hil::config Eigen3::Eigen)
hil_set_warnings(hil_dynamics)

add_executable(hil-dynamics main.cpp run_metrics.cpp tracking_metrics.cpp)
target_link_libraries(hil-dynamics PRIVATE hil::multibody hil::adcs_laws hil::node_runtime)
hil_set_warnings(hil-dynamics)
