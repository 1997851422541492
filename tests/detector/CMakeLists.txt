add_executable(test_detector test_static_detector.cpp test_orientation_set.cpp)
target_link_libraries(test_detector PRIVATE accelcal::calib accelcal::sim accelcal_warnings
                      GTest::gtest_main)
# The xsens recording (IMU-TK's test data); tests that need it skip when it is absent.
target_compile_definitions(test_detector PRIVATE
                           ACCELCAL_SHARED_DATA_DIR="${ACCELCAL_SHARED_DATA_DIR}")
include(GoogleTest)
gtest_discover_tests(test_detector PROPERTIES LABELS unit)
