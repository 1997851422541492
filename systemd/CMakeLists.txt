# systemd integration: the units, sysusers.d/tmpfiles.d/udev entries and their install rules.
# (daemon/systemd_notify.cpp, sd_notify and socket activation, is built with the daemon.)

# Where the daemon keeps its files. They must equal accelcald's defaults ([socket] path and
# [calibration] state_directory in daemon/config.hpp and config/accelcald.toml): the units
# create these directories and the socket, the daemon and accelctl use them.
set(ACCELCAL_STATE_DIRNAME accelcald CACHE STRING "Directory name under /var/lib (StateDirectory=)")
set(ACCELCAL_RUNTIME_DIRNAME accelcald CACHE STRING "Directory name under /run (RuntimeDirectory=)")
set(ACCELCAL_SOCKET_NAME accelcald.sock)
set(ACCELCAL_STATE_DIR /var/lib/${ACCELCAL_STATE_DIRNAME})
set(ACCELCAL_RUNTIME_DIR /run/${ACCELCAL_RUNTIME_DIRNAME})
set(ACCELCAL_SOCKET_PATH ${ACCELCAL_RUNTIME_DIR}/${ACCELCAL_SOCKET_NAME})
set(ACCELCAL_CONFIG_FILE ${CMAKE_INSTALL_FULL_SYSCONFDIR}/accelcal/accelcald.toml)
set(ACCELCAL_SBINDIR ${CMAKE_INSTALL_FULL_SBINDIR})
set(ACCELCAL_DOCDIR ${CMAKE_INSTALL_FULL_DOCDIR})

# Relative to the prefix: systemd, sysusers, tmpfiles and udev read both /usr/lib/... and
# /usr/local/lib/..., so a default (/usr/local) install works as well as the package (/usr).
set(ACCELCAL_SYSTEMD_UNITDIR lib/systemd/system CACHE STRING "Where the units go (under the prefix)")
set(ACCELCAL_SYSUSERSDIR lib/sysusers.d CACHE STRING "Where sysusers.d entries go")
set(ACCELCAL_TMPFILESDIR lib/tmpfiles.d CACHE STRING "Where tmpfiles.d entries go")
set(ACCELCAL_UDEVRULESDIR lib/udev/rules.d CACHE STRING "Where udev rules go")

set(_generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
configure_file(accelcald.service.in ${_generated}/accelcald.service @ONLY)
configure_file(accelcald.socket.in ${_generated}/accelcald.socket @ONLY)
configure_file(accelcal.sysusers ${_generated}/accelcal.conf @ONLY)
configure_file(accelcal.tmpfiles ${_generated}/tmpfiles/accelcal.conf @ONLY)

install(FILES ${_generated}/accelcald.service ${_generated}/accelcald.socket
        DESTINATION ${ACCELCAL_SYSTEMD_UNITDIR} COMPONENT deploy)
install(FILES ${_generated}/accelcal.conf DESTINATION ${ACCELCAL_SYSUSERSDIR} COMPONENT deploy)
install(FILES ${_generated}/tmpfiles/accelcal.conf DESTINATION ${ACCELCAL_TMPFILESDIR}
        COMPONENT deploy)
install(FILES 60-accelcal.rules DESTINATION ${ACCELCAL_UDEVRULESDIR} COMPONENT deploy)

# Made visible to tests/deploy and cmake/packaging.cmake (other directories).
set_property(GLOBAL PROPERTY ACCELCAL_UNIT_FILES ${_generated}/accelcald.service
                                                  ${_generated}/accelcald.socket)
set_property(GLOBAL PROPERTY ACCELCAL_SYSTEMD_UNITDIR ${ACCELCAL_SYSTEMD_UNITDIR})
set_property(GLOBAL PROPERTY ACCELCAL_STATE_DIR ${ACCELCAL_STATE_DIR})
set_property(GLOBAL PROPERTY ACCELCAL_SOCKET_PATH ${ACCELCAL_SOCKET_PATH})
