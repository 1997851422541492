# Runs the real `accelcal` binary (its path from CMake) end to end.
add_executable(test_tool test_solve.cpp test_bad_input.cpp test_commands.cpp test_xsens.cpp)
target_link_libraries(test_tool PRIVATE accelcal::io accelcal::calib accelcal_test_common fmt::fmt
                      accelcal_warnings GTest::gtest_main)
target_compile_definitions(test_tool PRIVATE
  ACCELCAL_BINARY="$<TARGET_FILE:accelcal>"
  ACCELCAL_SHARED_DATA_DIR="${ACCELCAL_SHARED_DATA_DIR}")
add_dependencies(test_tool accelcal)
include(GoogleTest)
gtest_discover_tests(test_tool PROPERTIES LABELS integration)
