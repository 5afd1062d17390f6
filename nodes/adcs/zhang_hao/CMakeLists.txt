# Seed 001 (Zhang & Hao) flight-software control laws: jet selection, two-wheel damping
# (reused from hil::adcs), jet alignment, jet firing, six-jet baseline, two-rotation maneuver
# and the mode logic. Pure library, no I/O.
add_library(hil_adcs_zhang_hao STATIC
  body_model.cpp
  controller.cpp
  in_plane_rotation.cpp
  jet_alignment.cpp
  jet_firing.cpp
  jet_selection.cpp
  maneuver.cpp)
add_library(hil::adcs_zhang_hao ALIAS hil_adcs_zhang_hao)
target_include_directories(hil_adcs_zhang_hao PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_adcs_zhang_hao PUBLIC hil::adcs Eigen3::Eigen)
hil_set_warnings(hil_adcs_zhang_hao)
