# Where the system-integration files go for an install to PREFIX, decided when installing (not
# when configuring), so that one build tree installs consistently anywhere: `cmake --install`
# to the default /usr/local, and `cpack -G DEB` to /usr (cmake/packaging.cmake) from the same
# tree. Used by systemd/install_system_files.cmake.in (at install time) and tests/deploy (configure).
#
# accelcal_install_layout(PREFIX) sets:
#   ACCELCAL_ETC_DIR       /etc for /usr (as Debian configures), else PREFIX/etc
#   ACCELCAL_UNIT_DIR      systemd's own unit directory for /usr (/lib/systemd/system on
#                          Debian 12, ACCELCAL_SYSTEM_UNITDIR_FOR_USR), else PREFIX/lib/systemd/system
#   ACCELCAL_UDEV_RULES_DIR  likewise for udev (/lib/udev/rules.d on Debian 12)
# (systemd and udev read PREFIX=/usr/local's directories as well.)
macro(accelcal_install_layout prefix)
  if("${prefix}" STREQUAL "/usr")
    set(ACCELCAL_ETC_DIR /etc)
    set(ACCELCAL_UNIT_DIR "${ACCELCAL_SYSTEM_UNITDIR_FOR_USR}")
    set(ACCELCAL_UDEV_RULES_DIR "${ACCELCAL_UDEVDIR_FOR_USR}/rules.d")
  else()
    set(ACCELCAL_ETC_DIR "${prefix}/etc")
    set(ACCELCAL_UNIT_DIR "${prefix}/lib/systemd/system")
    set(ACCELCAL_UDEV_RULES_DIR "${prefix}/lib/udev/rules.d")
  endif()
  set(ACCELCAL_CONFIG_FILE "${ACCELCAL_ETC_DIR}/accelcal/accelcald.toml")
endmacro()
