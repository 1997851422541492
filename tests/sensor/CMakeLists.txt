# Sensor room tests: the MPU6050 driver against the register-level SimChip on a virtual clock,
# the SimChip itself, and the Linux i2c-dev bus's error paths (no I2C hardware needed).
include(GoogleTest)
add_executable(accelcal_sensor_tests
  test_linux_i2c_bus.cpp
  test_mpu6050_configure.cpp
  test_mpu6050_faults.cpp
  test_mpu6050_fifo.cpp
  test_mpu6050_probe.cpp
  test_sim_chip.cpp
  test_sim_gyro.cpp
  test_sim_physics.cpp)
target_link_libraries(accelcal_sensor_tests PRIVATE accelcal::sensor_sim accelcal::calib
                      GTest::gtest_main
                      fmt::fmt accelcal_warnings)
gtest_discover_tests(accelcal_sensor_tests PROPERTIES LABELS unit)
