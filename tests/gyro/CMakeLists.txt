# The gyroscope solver: the rate integrator against analytic motions, recovery of a known gyro
# error from synthetic turns, and the xsens recording against IMU-TK's published parameters.
add_executable(test_gyro
  test_gyro_xsens.cpp
  test_rate_integrator.cpp)
target_link_libraries(test_gyro PRIVATE accelcal::calib accelcal::io accelcal_warnings
                      GTest::gtest_main)
target_compile_definitions(test_gyro PRIVATE
                           ACCELCAL_SHARED_DATA_DIR="${ACCELCAL_SHARED_DATA_DIR}")
include(GoogleTest)
gtest_discover_tests(test_gyro PROPERTIES LABELS unit)
