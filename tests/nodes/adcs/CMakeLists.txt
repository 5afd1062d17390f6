add_executable(test_damping_law test_damping_law.cpp)
target_link_libraries(test_damping_law PRIVATE hil::adcs hil::dynamics hil::test_support)
hil_set_warnings(test_damping_law)
gtest_discover_tests(test_damping_law PROPERTIES LABELS unit)
# Wheel FDIR residuals and EMCY isolation against a stepped rotor.
add_executable(test_wheel_fdir test_wheel_fdir.cpp)
target_link_libraries(test_wheel_fdir PRIVATE hil::adcs hil::test_support)
hil_set_warnings(test_wheel_fdir)
gtest_discover_tests(test_wheel_fdir PROPERTIES LABELS unit)
# Law fdir: reconfiguration on wheel availability, and its configuration errors.
add_executable(test_fdir_law test_fdir_law.cpp)
target_link_libraries(test_fdir_law PRIVATE hil::adcs_laws hil::test_support)
hil_set_warnings(test_fdir_law)
gtest_discover_tests(test_fdir_law PROPERTIES LABELS unit)
add_subdirectory(zhang_hao)
add_subdirectory(gou_li)

# Every shipped law steps without the heap. The laws and the config loader are compiled into
# this executable with EIGEN_RUNTIME_NO_MALLOC and without NDEBUG (Eigen's check is an
# eigen_assert), so every translation unit sees the same checked Eigen.
file(GLOB hil_zh_sources ${HIL_SOURCE_DIR}/nodes/adcs/zhang_hao/*.cpp)
file(GLOB hil_gl_sources ${HIL_SOURCE_DIR}/nodes/adcs/gou_li/*.cpp)
add_executable(test_laws_no_alloc test_laws_no_alloc.cpp
  ${HIL_SOURCE_DIR}/nodes/adcs/law_factory.cpp
  ${HIL_SOURCE_DIR}/nodes/adcs/damping_law.cpp
  ${hil_zh_sources} ${hil_gl_sources}
  ${HIL_SOURCE_DIR}/nodes/common/scenario.cpp
  ${HIL_SOURCE_DIR}/nodes/common/spacecraft.cpp
  ${HIL_SOURCE_DIR}/nodes/common/device_profile.cpp
  ${HIL_SOURCE_DIR}/nodes/common/faults.cpp
  ${HIL_SOURCE_DIR}/nodes/common/faults_device.cpp ${HIL_SOURCE_DIR}/nodes/common/faults_can.cpp
  ${HIL_SOURCE_DIR}/nodes/common/faults_sensor.cpp ${HIL_SOURCE_DIR}/nodes/common/faults_process.cpp
  ${HIL_SOURCE_DIR}/nodes/common/yaml_reader.cpp)
target_compile_definitions(test_laws_no_alloc PRIVATE EIGEN_RUNTIME_NO_MALLOC
  HIL_SOURCE_CONFIG_DIR="${HIL_SOURCE_DIR}/config")
target_compile_options(test_laws_no_alloc PRIVATE -UNDEBUG)
target_link_libraries(test_laws_no_alloc PRIVATE Eigen3::Eigen yaml-cpp hil::bus_canopen hil::test_support
  hil::test_alloc_counter)
hil_set_warnings(test_laws_no_alloc)
gtest_discover_tests(test_laws_no_alloc PROPERTIES LABELS unit)

# The sensor monitor (gyro and star-tracker fault detection) against a simulated body.
add_executable(test_sensor_monitor test_sensor_monitor.cpp)
target_link_libraries(test_sensor_monitor PRIVATE hil::adcs hil::test_support hil::test_alloc_counter)
hil_set_warnings(test_sensor_monitor)
gtest_discover_tests(test_sensor_monitor PROPERTIES LABELS unit)

add_executable(test_jet_fdir test_jet_fdir.cpp)
target_link_libraries(test_jet_fdir PRIVATE hil::adcs hil::test_support)
hil_set_warnings(test_jet_fdir)
gtest_discover_tests(test_jet_fdir PROPERTIES LABELS unit)

add_executable(test_gimbal_fdir test_gimbal_fdir.cpp)
target_link_libraries(test_gimbal_fdir PRIVATE hil::adcs hil::test_support)
hil_set_warnings(test_gimbal_fdir)
gtest_discover_tests(test_gimbal_fdir PROPERTIES LABELS unit)
