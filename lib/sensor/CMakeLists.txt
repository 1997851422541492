# The sensor room: the I2cBus interface, the Linux i2c-dev bus, the MPU6050 register map and
# driver, and the register-level simulated MPU6050 (SimChip) the driver runs against unchanged.
# sim_physics.cpp plugs lib/sim's operator and sensor model into SimChip; it is the only file
# that depends on accelcal_sim.
file(GLOB ACCELCAL_SENSOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(accelcal_sensor STATIC ${ACCELCAL_SENSOR_SOURCES})
add_library(accelcal::sensor ALIAS accelcal_sensor)
target_include_directories(accelcal_sensor PUBLIC ${PROJECT_SOURCE_DIR}/lib)
# accelcal_sim is added after this folder; CMake resolves the name when it generates.
target_link_libraries(accelcal_sensor PUBLIC accelcal::core accelcal_sim PRIVATE fmt::fmt accelcal_warnings)
set_target_properties(accelcal_sensor PROPERTIES POSITION_INDEPENDENT_CODE ON)
