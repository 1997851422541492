# accelcal-mqtt: the MQTT bridge and gpsd-dialect listener, a separate hardened process that is
# a client of accelcald's socket (links lib/protocol only, never the daemon's folder).
add_library(accelcal_mqtt_bridge STATIC bridge_config.cpp topic_names.cpp publish_queue.cpp
            sample_batcher.cpp mqtt_link.cpp daemon_link.cpp gpsd_server.cpp bridge.cpp)
target_include_directories(accelcal_mqtt_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accelcal_mqtt_bridge PUBLIC accelcal::protocol PkgConfig::MOSQUITTO
                      PkgConfig::TOMLPP fmt::fmt spdlog::spdlog PRIVATE accelcal_warnings)
add_executable(accelcal-mqtt main.cpp)
target_link_libraries(accelcal-mqtt PRIVATE accelcal_mqtt_bridge CLI11::CLI11 accelcal_warnings)
# Installed with its manual page (man/), unit and configuration (systemd/, the package's
# conffiles in cmake/packaging.cmake); not enabled by the package.
install(TARGETS accelcal-mqtt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
