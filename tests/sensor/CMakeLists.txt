# Sensor room tests: the MPU6050 driver against the register-level SimChip on a virtual clock,
# the SimChip itself, and the Linux i2c-dev bus's error paths (no I2C hardware needed).
include(GoogleTest)
file(GLOB ACCELCAL_SENSOR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(accelcal_sensor_tests ${ACCELCAL_SENSOR_TEST_SOURCES})
target_link_libraries(accelcal_sensor_tests PRIVATE accelcal::sensor accelcal::sim GTest::gtest_main
                      fmt::fmt accelcal_warnings)
gtest_discover_tests(accelcal_sensor_tests PROPERTIES LABELS unit)
