# accelcal-mqtt: unit tests of its pieces, and end-to-end tests against a real Mosquitto
# (Debian's mosquitto, started by each test on 127.0.0.1 and a free port), the real accelcald
# on its simulated sensor and real subscribers (libmosquitto, gpspipe, python3-gps).
add_executable(test_mqtt_units test_config.cpp test_publish_queue.cpp test_sample_batcher.cpp)
target_link_libraries(test_mqtt_units PRIVATE accelcal_mqtt_bridge accelcal_test_common
                      accelcal_warnings GTest::gtest_main)
include(GoogleTest)
target_compile_definitions(test_mqtt_units PRIVATE ACCELCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_mqtt_units PROPERTIES LABELS unit TIMEOUT 60)

add_executable(test_mqtt_bridge ../daemon/daemon_process.cpp test_bridge_broker.cpp
               test_bridge_faults.cpp test_gpsd_clients.cpp)
target_link_libraries(test_mqtt_bridge PRIVATE accelcal::protocol accelcal_test_common
                      PkgConfig::MOSQUITTO nlohmann_json::nlohmann_json fmt::fmt
                      accelcal_warnings GTest::gtest_main)
target_compile_definitions(test_mqtt_bridge PRIVATE
  ACCELCALD_PATH="$<TARGET_FILE:accelcald>"
  ACCELCAL_MQTT_PATH="$<TARGET_FILE:accelcal-mqtt>")
add_dependencies(test_mqtt_bridge accelcald accelcal-mqtt)
# The minute-long run is labelled mqtt on its own (ctest -L mqtt); the others (about 40 s in
# all) are ordinary integration tests. ctest -R "^Bridge" runs every one.
gtest_discover_tests(test_mqtt_bridge TEST_FILTER "-BridgeBrokerLong.*"
                     PROPERTIES LABELS integration TIMEOUT 120 DISCOVERY_TIMEOUT 30)
gtest_discover_tests(test_mqtt_bridge TEST_FILTER "BridgeBrokerLong.*"
                     PROPERTIES LABELS "mqtt" TIMEOUT 180 DISCOVERY_TIMEOUT 30)
