add_executable(test_detector test_static_detector.cpp test_orientation_set.cpp
               test_health_monitor.cpp test_service_refinement.cpp)
target_link_libraries(test_detector PRIVATE accelcal::calib accelcal::sim accelcal_test_xsens
                      accelcal_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_detector PROPERTIES LABELS unit)
