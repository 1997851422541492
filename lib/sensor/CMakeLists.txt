# The sensor room, two libraries:
# - accelcal::sensor: the I2cBus interface, the Linux i2c-dev bus, the MPU6050 register map and
#   driver. What runs against a real chip; no simulator in it.
# - accelcal::sensor_sim: the register-level simulated MPU6050 (SimChip) the driver runs against
#   unchanged, and sim_physics.cpp, which plugs lib/sim's operator and sensor model into it.
#   Linked only by what offers the simulated sensor (accelcald's [sensor] simulate, accelcal
#   simulate/read/probe --simulate, the QEMU feeder) and by tests and benchmarks.
add_library(accelcal_sensor STATIC
  i2c_errors.cpp
  invensense_parts.cpp
  linux_i2c_bus.cpp
  mpu6050.cpp
  raw_sample.cpp
  register_names.cpp)
add_library(accelcal::sensor ALIAS accelcal_sensor)
target_include_directories(accelcal_sensor PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(accelcal_sensor PUBLIC accelcal::core PRIVATE fmt::fmt accelcal_warnings)
set_target_properties(accelcal_sensor PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(accelcal_sensor_sim STATIC
  sim_chip.cpp
  sim_physics.cpp)
add_library(accelcal::sensor_sim ALIAS accelcal_sensor_sim)
target_link_libraries(accelcal_sensor_sim PUBLIC accelcal::sensor accelcal::sim
                      PRIVATE accelcal_warnings)
set_target_properties(accelcal_sensor_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
