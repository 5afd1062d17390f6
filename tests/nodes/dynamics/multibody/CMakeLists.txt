# Spacecraft schema errors and the shipped spacecraft files.
add_executable(test_spacecraft_config test_spacecraft_config.cpp)
target_link_libraries(test_spacecraft_config PRIVATE hil::config hil::test_support)
hil_set_warnings(test_spacecraft_config)
gtest_discover_tests(test_spacecraft_config PROPERTIES LABELS unit)

# Plant physics: conservation, generalized inertia against seed 000, rigid-body and gyrostat
# limits, determinism.
add_executable(test_multibody test_multibody.cpp)
target_link_libraries(test_multibody PRIVATE hil::multibody hil::dynamics hil::test_support)
hil_set_warnings(test_multibody)
gtest_discover_tests(test_multibody PROPERTIES LABELS unit)

# No allocation on the real-time path. The plant and the config loader are compiled into this
# executable with EIGEN_RUNTIME_NO_MALLOC and without NDEBUG (Eigen's check is an
# eigen_assert), so every translation unit sees the same checked Eigen.
add_executable(test_multibody_no_alloc test_multibody_no_alloc.cpp
  ${HIL_SOURCE_DIR}/nodes/dynamics/multibody/multibody.cpp
  ${HIL_SOURCE_DIR}/nodes/common/spacecraft.cpp
  ${HIL_SOURCE_DIR}/nodes/common/yaml_reader.cpp)
target_compile_definitions(test_multibody_no_alloc PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(test_multibody_no_alloc PRIVATE -UNDEBUG)
target_link_libraries(test_multibody_no_alloc PRIVATE Eigen3::Eigen yaml-cpp hil::test_support)
hil_set_warnings(test_multibody_no_alloc)
gtest_discover_tests(test_multibody_no_alloc PROPERTIES LABELS unit)
