# Helpers every test room shares, header-only: a temporary directory per test, small file
# reads and writes, running a program with a timeout. Include as "common/<name>.hpp".
# tests/CMakeLists.txt adds this folder before every other test room.
add_library(accelcal_test_common INTERFACE)
add_library(accelcal::test_common ALIAS accelcal_test_common)
target_include_directories(accelcal_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accelcal_test_common INTERFACE accelcal::core)  # accelcal/unique_fd.hpp

# The xsens recording (IMU-TK's test data, ../shared/data/xsens): where it is and the holds our
# detector finds in it ("xsens/xsens_recording.hpp"), for the tests and benchmarks that use it.
add_library(accelcal_test_xsens INTERFACE)
target_include_directories(accelcal_test_xsens INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accelcal_test_xsens INTERFACE accelcal::calib)
target_compile_definitions(accelcal_test_xsens INTERFACE
                           ACCELCAL_SHARED_DATA_DIR="${ACCELCAL_SHARED_DATA_DIR}")
