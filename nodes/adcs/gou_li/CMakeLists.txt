# Seed 000 (Gou & Li): three-body generalized inertia, Fig. 2 command generator and the
# PID + feedforward law of eq. (13). A pure library; the node that runs it links hil::adcs_gou_li.
add_library(hil_adcs_gou_li STATIC
  three_body_model.cpp
  slew_profile.cpp
  pid_feedforward.cpp)
add_library(hil::adcs_gou_li ALIAS hil_adcs_gou_li)
target_include_directories(hil_adcs_gou_li PUBLIC ${HIL_SOURCE_DIR})
target_link_libraries(hil_adcs_gou_li PUBLIC Eigen3::Eigen)
hil_set_warnings(hil_adcs_gou_li)
