# Integration tests: the real accelcald binary on the simulated sensor, with real socket
# clients (lib/protocol's Connection, accelctl). Each test runs its own daemon in a temp dir
# with a unique socket; every wait is bounded.
add_executable(test_daemon daemon_process.cpp test_protocol_session.cpp test_calibration_flow.cpp
               test_robustness.cpp test_ring_watch.cpp test_python_client.cpp
               test_hostile_input.cpp test_hostile_clients.cpp test_kept_holds.cpp
               test_level.cpp test_health.cpp test_gyro_stream.cpp test_tilt_session.cpp)
target_link_libraries(test_daemon PRIVATE accelcal::protocol accelcal::io accelcal::sim
                      accelcal::calib accelcal::sensor accelcal_test_common accelcal_warnings fmt::fmt
                      GTest::gtest_main)
target_compile_definitions(test_daemon PRIVATE
  ACCELCALD_PATH="$<TARGET_FILE:accelcald>"
  ACCELCTL_PATH="$<TARGET_FILE:accelctl>"
  ACCELCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_daemon accelcald accelctl)
include(GoogleTest)
gtest_discover_tests(test_daemon PROPERTIES LABELS integration TIMEOUT 120
                     DISCOVERY_TIMEOUT 30)

# Unit tests of daemon pieces on real fds (no daemon process).
add_executable(test_daemon_units test_socket_batch.cpp test_timer_grid.cpp test_server.cpp
               test_session.cpp test_config.cpp)
target_link_libraries(test_daemon_units PRIVATE accelcald_core accelcal_test_common
                      accelcal_warnings GTest::gtest_main)
gtest_discover_tests(test_daemon_units PROPERTIES LABELS unit TIMEOUT 60)
