# The gyroscope solver: the rate integrator against analytic motions, recovery of a known gyro
# error from synthetic turns, and the xsens recording against IMU-TK's published parameters.
add_executable(test_gyro
  test_gyro_xsens.cpp
  test_rate_integrator.cpp)
target_link_libraries(test_gyro PRIVATE accelcal::calib accelcal::io accelcal_test_xsens
                      accelcal_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_gyro PROPERTIES LABELS unit)
