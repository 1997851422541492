# Helpers every test room shares, header-only: a temporary directory per test, small file
# reads and writes, running a program with a timeout. Include as "common/<name>.hpp".
# tests/CMakeLists.txt adds this folder before every other test room.
add_library(accelcal_test_common INTERFACE)
add_library(accelcal::test_common ALIAS accelcal_test_common)
target_include_directories(accelcal_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accelcal_test_common INTERFACE accelcal::core)  # accelcal/unique_fd.hpp
