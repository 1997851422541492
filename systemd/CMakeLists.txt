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

# The units, one per line (accelcald.service.in -> accelcald.service). A new program's unit is
# one more line here (and one in cmake/packaging.cmake's ACCELCAL_DEB_UNITS if the package
# should handle it in its maintainer scripts).
set(ACCELCAL_UNITS
  accelcald.service
  accelcald.socket
  accelcal-mqtt.service)

# An install to /usr (the package) puts units and udev rules where this system's systemd and
# udev keep theirs (Debian 12: /lib/..., Debian 13: /usr/lib/...); see cmake/install_layout.cmake.
pkg_get_variable(ACCELCAL_SYSTEM_UNITDIR_FOR_USR systemd systemdsystemunitdir)
pkg_get_variable(ACCELCAL_UDEVDIR_FOR_USR udev udevdir)
if(NOT ACCELCAL_SYSTEM_UNITDIR_FOR_USR)
  set(ACCELCAL_SYSTEM_UNITDIR_FOR_USR /lib/systemd/system)
endif()
if(NOT ACCELCAL_UDEVDIR_FOR_USR)
  set(ACCELCAL_UDEVDIR_FOR_USR /lib/udev)
endif()
configure_file(install_system_files.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/install_system_files.cmake @ONLY)
install(SCRIPT ${CMAKE_CURRENT_BINARY_DIR}/install_system_files.cmake COMPONENT deploy)

set(_generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
configure_file(accelcal.sysusers ${_generated}/accelcal.conf @ONLY)
configure_file(accelcal.tmpfiles ${_generated}/tmpfiles/accelcal.conf @ONLY)
install(FILES ${_generated}/accelcal.conf DESTINATION lib/sysusers.d COMPONENT deploy)
install(FILES ${_generated}/tmpfiles/accelcal.conf DESTINATION lib/tmpfiles.d COMPONENT deploy)

# Made visible to tests/deploy and cmake/packaging.cmake (other directories).
set_property(GLOBAL PROPERTY ACCELCAL_UNITS ${ACCELCAL_UNITS})
set_property(GLOBAL PROPERTY ACCELCAL_STATE_DIR ${ACCELCAL_STATE_DIR})
set_property(GLOBAL PROPERTY ACCELCAL_SOCKET_PATH ${ACCELCAL_SOCKET_PATH})
set_property(GLOBAL PROPERTY ACCELCAL_SYSTEM_UNITDIR_FOR_USR ${ACCELCAL_SYSTEM_UNITDIR_FOR_USR})
set_property(GLOBAL PROPERTY ACCELCAL_UDEVDIR_FOR_USR ${ACCELCAL_UDEVDIR_FOR_USR})
