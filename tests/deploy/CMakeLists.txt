# Deployment: the systemd glue (unit tests, also run on arm64 under qemu) and checks of what
# `cmake --install` produces (units verified and rated by systemd-analyze, sysusers entry).
include(GoogleTest)
# The daemon's source file itself, so this test needs nothing else of the daemon.
add_executable(test_systemd_notify test_systemd_notify.cpp
                                   ${PROJECT_SOURCE_DIR}/daemon/systemd_notify.cpp)
target_include_directories(test_systemd_notify PRIVATE ${PROJECT_SOURCE_DIR}/daemon)
target_link_libraries(test_systemd_notify PRIVATE accelcal::core accelcal_test_common
                      PkgConfig::SYSTEMD accelcal_warnings GTest::gtest_main)
gtest_discover_tests(test_systemd_notify PROPERTIES LABELS unit)

# The install checks run host tools on the installed tree; not for a cross build.
find_program(ACCELCAL_SYSTEMD_ANALYZE systemd-analyze)
if(CMAKE_CROSSCOMPILING OR NOT ACCELCAL_SYSTEMD_ANALYZE)
  return()
endif()

# What the service's exposure may be at most: "SAFE" is below 2.0 in systemd-analyze's terms
# (for comparison, on Debian 12: gpsd 9.6, chrony 3.7, systemd-timesyncd 2.3).
set(ACCELCAL_MAX_EXPOSURE 2.0 CACHE STRING "Highest systemd-analyze security exposure accepted")

set(_check ${CMAKE_CURRENT_SOURCE_DIR}/check-install.sh ${PROJECT_BINARY_DIR}
           ${CMAKE_INSTALL_PREFIX})
# The checks below look up what they need in the installed tree (ACCELCAL_UNIT_DIR).
# Where this build tree's default install puts the system files (cmake/install_layout.cmake).
get_property(ACCELCAL_SYSTEM_UNITDIR_FOR_USR GLOBAL PROPERTY ACCELCAL_SYSTEM_UNITDIR_FOR_USR)
get_property(ACCELCAL_UDEVDIR_FOR_USR GLOBAL PROPERTY ACCELCAL_UDEVDIR_FOR_USR)
include(${PROJECT_SOURCE_DIR}/cmake/install_layout.cmake)
accelcal_install_layout(${CMAKE_INSTALL_PREFIX})
set(_expected ${ACCELCAL_UNIT_DIR}/accelcald.service ${ACCELCAL_UNIT_DIR}/accelcald.socket
              lib/sysusers.d/accelcal.conf lib/tmpfiles.d/accelcal.conf
              ${ACCELCAL_UDEV_RULES_DIR}/60-accelcal.rules ${CMAKE_INSTALL_DOCDIR}/deployment.md
              ${CMAKE_INSTALL_DOCDIR}/install-raspberry-pi.md
              ${CMAKE_INSTALL_SBINDIR}/accelcald ${CMAKE_INSTALL_BINDIR}/accelctl
              ${CMAKE_INSTALL_BINDIR}/accelcal ${CMAKE_INSTALL_BINDIR}/accelcal-gpio-probe
              ${ACCELCAL_CONFIG_FILE} ${ACCELCAL_UNIT_DIR}/accelcal-mqtt.service
              ${CMAKE_INSTALL_BINDIR}/accelcal-mqtt ${ACCELCAL_ETC_DIR}/accelcal/accelcal-mqtt.toml
              ${CMAKE_INSTALL_MANDIR}/man1/accelcal-mqtt.1.gz)

add_test(NAME deploy.install_files COMMAND ${_check} files ${_expected})
add_test(NAME deploy.sysusers COMMAND ${_check} sysusers)
add_test(NAME deploy.security_exposure COMMAND ${_check} security ${ACCELCAL_MAX_EXPOSURE})
# The bridge has the network it exists for (AF_INET/AF_INET6): a little more than the daemon.
set(ACCELCAL_MQTT_MAX_EXPOSURE 2.5 CACHE STRING "Highest exposure accepted for accelcal-mqtt")
add_test(NAME deploy.mqtt_security_exposure
         COMMAND ${_check} security ${ACCELCAL_MQTT_MAX_EXPOSURE} accelcal-mqtt.service)
# verify needs the programs' binaries (ExecStart=): the built ones stand in for the installed ones.
add_test(NAME deploy.systemd_verify
         COMMAND ${_check} verify $<TARGET_FILE:accelcald> $<TARGET_FILE:accelcal-mqtt>)
get_property(_socket GLOBAL PROPERTY ACCELCAL_SOCKET_PATH)
get_property(_state GLOBAL PROPERTY ACCELCAL_STATE_DIR)
add_test(NAME deploy.paths_match_daemon
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-paths.sh $<TARGET_FILE:accelcald>
                 ${PROJECT_SOURCE_DIR}/config/accelcald.toml ${_socket} ${_state})
set(_tests deploy.install_files deploy.sysusers deploy.security_exposure
           deploy.mqtt_security_exposure deploy.systemd_verify
           deploy.paths_match_daemon)
# The real daemon started as the units start it: socket passed, sd_notify, watchdog.
find_program(ACCELCAL_SOCKET_ACTIVATE systemd-socket-activate REQUIRED)
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME deploy.socket_activation
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_activation.py
                 $<TARGET_FILE:accelcald> ${PROJECT_SOURCE_DIR}/config/accelcald.toml)
list(APPEND _tests deploy.socket_activation)
# Each test installs into its own temporary root; they share nothing and may run in parallel.
set_tests_properties(${_tests} PROPERTIES LABELS "integration;deploy" TIMEOUT 120)
