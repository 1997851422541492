# Simulated physics: operator scripts (poses, turns, tremor, jolts, temperature), the sensor's
# true error and noise, and a sampled accelerometer stream. Knows nothing of registers or buses
# (the register-level chip, accelcal::sensor_sim in lib/sensor, builds on this).
add_library(accelcal_sim STATIC
  gyro_model.cpp
  operator.cpp
  random.cpp
  script.cpp
  sensor_model.cpp
  simulated_accelerometer.cpp
  temperature_profile.cpp)
add_library(accelcal::sim ALIAS accelcal_sim)
target_include_directories(accelcal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(accelcal_sim PUBLIC accelcal::core Eigen3::Eigen PRIVATE accelcal_warnings)
set_target_properties(accelcal_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
