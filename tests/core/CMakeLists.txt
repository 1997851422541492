add_executable(test_core test_gravity.cpp test_calibration.cpp test_alignment.cpp
                         test_calibration_summary.cpp)
target_link_libraries(test_core PRIVATE accelcal::core accelcal_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_core PROPERTIES LABELS unit)
