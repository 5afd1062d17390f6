# General rigid multibody plant: free-floating central body with rotors and thrusters, plus a
# tree of appendages on revolute joints (CRBA + RNEA, fixed-step RK4).
add_library(hil_multibody STATIC multibody.cpp)
add_library(hil::multibody ALIAS hil_multibody)
target_include_directories(hil_multibody PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_multibody PUBLIC hil::config Eigen3::Eigen)
hil_set_warnings(hil_multibody)
