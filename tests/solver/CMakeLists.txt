file(GLOB ACCELCAL_SOLVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_solver ${ACCELCAL_SOLVER_TESTS})
target_link_libraries(test_solver PRIVATE accelcal::calib accelcal::sim accelcal_warnings
                      GTest::gtest_main)
target_compile_definitions(test_solver PRIVATE
                           ACCELCAL_SHARED_DATA_DIR="${ACCELCAL_SHARED_DATA_DIR}")
include(GoogleTest)
gtest_discover_tests(test_solver PROPERTIES LABELS unit)
