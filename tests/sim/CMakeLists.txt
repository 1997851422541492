add_executable(test_sim test_random.cpp test_operator.cpp test_sensor_model.cpp
                        test_simulated_accelerometer.cpp)
target_link_libraries(test_sim PRIVATE accelcal::sim accelcal_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_sim PROPERTIES LABELS unit)
