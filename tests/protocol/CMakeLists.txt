find_package(Threads REQUIRED)
add_executable(test_protocol test_codec.cpp test_command.cpp test_sample_ring.cpp
               test_sample_ring_socket.cpp test_sample_ring_paced.cpp test_connection_read.cpp)
target_link_libraries(test_protocol PRIVATE accelcal::protocol accelcal_warnings GTest::gtest_main
                      Threads::Threads)
include(GoogleTest)
gtest_discover_tests(test_protocol PROPERTIES LABELS unit)
