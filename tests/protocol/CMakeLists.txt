add_executable(test_protocol test_codec.cpp test_command.cpp)
target_link_libraries(test_protocol PRIVATE accelcal::protocol accelcal_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_protocol PROPERTIES LABELS unit)
