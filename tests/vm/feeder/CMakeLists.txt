# The feeder that plays the MPU6050 on i2c-stub in the QEMU tests (see feeder.cpp).
add_executable(accelcal_vm_feeder feeder.cpp stub_bus.cpp)
target_link_libraries(accelcal_vm_feeder PRIVATE accelcal::sensor_sim accelcal::io
                      CLI11::CLI11 fmt::fmt accelcal_warnings)
