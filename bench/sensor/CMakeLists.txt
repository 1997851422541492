# The MPU6050 driver's cost per sample: against the simulated chip on a virtual clock (driver +
# chip), against a canned FIFO (driver alone), and the frame conversion to g.
add_executable(bench_sensor bench_mpu6050.cpp)
target_link_libraries(bench_sensor PRIVATE accelcal::sensor_sim benchmark::benchmark accelcal_warnings)
