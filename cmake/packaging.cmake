# Debian package (CPack DEB) for amd64 and arm64: `cpack -G DEB` in any build tree gives the
# package for /usr with its configuration in /etc, whatever CMAKE_INSTALL_PREFIX the tree was
# configured with (the system files' places are decided at install time,
# cmake/install_layout.cmake). tools/ci/cross-arm64.sh --package builds the arm64 one;
# tools/ci/lintian.sh checks both.
#
# Dependencies are not written by hand: dpkg-shlibdeps reads the libraries each binary links
# and names the packages of the Debian release the package is built on, so a build on Debian 12
# depends on libgpiod2, libfmt9, ... and one on Debian 13 on libgpiod3, libfmt10, ... Build the
# package on (or for) the release it is installed on.
# The maintainer scripts create the user and directories and enable nothing.

# The one place the package's maintainer is named (Maintainer:, debian changelog).
set(ACCELCAL_MAINTAINER "accelcal maintainers <accelcal@users.noreply.github.com>" CACHE STRING
    "Maintainer of the Debian package: \"Name <address>\"")
# What the package contains: everything but the C++ development files (component dev, which
# `cmake --install` installs for find_package(accelcal) clients).
set(ACCELCAL_DEB_COMPONENTS Unspecified deploy)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME accelcal)
set(CPACK_PACKAGE_VENDOR accelcal)
set(CPACK_PACKAGE_CONTACT "${ACCELCAL_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${ACCELCAL_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "field calibration of MPU6050 accelerometers")
# Wrapped by hand: CPack copies each line into the control file as it is (lintian: <= 80).
set(CPACK_PACKAGE_DESCRIPTION
    "accelcald reads an InvenSense MPU6050 accelerometer over I2C, calibrates it
in the field while the operator turns it through still orientations (scale,
cross-axis terms and offset, solved with Ceres, with the next pose to take
suggested), stores the result atomically and serves corrected acceleration to
local programs on a Unix socket, under a hardened systemd unit.
.
accelctl is the daemon's client (status, calibration, samples), accelcal
calibrates recorded data offline, and accelcal-gpio-probe checks the wiring of
the calibration button, status LED and data-ready line, and accelcal-mqtt
publishes the daemon's state and samples to an MQTT broker (a separate,
disabled unit). Manual pages and a standard-library Python client (an
example) are included.")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)  # what CMAKE_INSTALL_PREFIX is when cpack installs (SET_DESTDIR)
# The install scripts see CMAKE_INSTALL_PREFIX=/usr (and DESTDIR = the staging directory), so
# the units name /usr/sbin/accelcald and /etc/accelcal/accelcald.toml.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_CMAKE_PROJECTS "")
foreach(component IN LISTS ACCELCAL_DEB_COMPONENTS)
  list(APPEND CPACK_INSTALL_CMAKE_PROJECTS ${PROJECT_BINARY_DIR} ${PROJECT_NAME} ${component} /)
endforeach()

# Debian's name for the target architecture.
if(CMAKE_CROSSCOMPILING)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
    set(_deb_arch arm64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|amd64)$")
    set(_deb_arch amd64)
  else()
    set(_deb_arch ${CMAKE_SYSTEM_PROCESSOR})
  endif()
else()
  execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE _deb_arch
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT _deb_arch)
    set(_deb_arch amd64)
  endif()
endif()
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${_deb_arch})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # accelcal_0.1.0_arm64.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://github.com/accelcal/accelcal")

# Debug information stays in the build tree: it is most of the binaries' size (RelWithDebInfo:
# ~100 MB for accelcald on arm64), too much for a Pi's SD card.
set(CPACK_STRIP_FILES TRUE)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The units use ProtectProc= (247) and PrivateIPC= (248); systemd-sysusers and
# systemd-tmpfiles come with systemd. Debian 12 has 252, Debian 13 has 257.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd (>= 248)")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "i2c-tools")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3, gpiod")

# A cross build may take some target libraries from outside the dpkg database (see
# tools/ci/cross-arm64.sh: Ceres and glog on Debian 12); their shlibs entries, given here,
# tell dpkg-shlibdeps which packages provide them.
set(ACCELCAL_ARM64_SHLIBS_LOCAL "" CACHE FILEPATH
    "shlibs file for target libraries that dpkg does not know (cross builds)")
if(ACCELCAL_ARM64_SHLIBS_LOCAL AND EXISTS "${ACCELCAL_ARM64_SHLIBS_LOCAL}")
  get_filename_component(_extra_libdir "${ACCELCAL_ARM64_SHLIBS_LOCAL}" DIRECTORY)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS
      "${_extra_libdir}/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}")
  set(CPACK_ACCELCAL_SHLIBS_LOCAL "${ACCELCAL_ARM64_SHLIBS_LOCAL}")
  list(APPEND CPACK_PRE_BUILD_SCRIPTS ${CMAKE_CURRENT_LIST_DIR}/deb/shlibs-local.cmake)
endif()

# Maintainer scripts (cmake/deb/*.in; the unit handling is what dh_installsystemd
# --no-enable --no-start generates: deb-systemd-helper, deb-systemd-invoke) and the
# configuration file kept across upgrades. A new program's unit joins ACCELCAL_DEB_UNITS.
set(ACCELCAL_DEB_UNITS accelcald.service accelcald.socket accelcal-mqtt.service)
list(JOIN ACCELCAL_DEB_UNITS " " ACCELCAL_DEB_UNITS_WORDS)
get_property(ACCELCAL_STATE_DIR GLOBAL PROPERTY ACCELCAL_STATE_DIR)
get_property(_socket GLOBAL PROPERTY ACCELCAL_SOCKET_PATH)
get_filename_component(ACCELCAL_RUNTIME_DIR "${_socket}" DIRECTORY)
set(ACCELCAL_SYSUSERS_NAME accelcal.conf)
set(ACCELCAL_TMPFILES_NAME accelcal.conf)
set(_deb ${PROJECT_BINARY_DIR}/deb-control)
foreach(script postinst prerm postrm)
  configure_file(${CMAKE_CURRENT_LIST_DIR}/deb/${script}.in ${_deb}/${script} @ONLY)
endforeach()
file(WRITE ${_deb}/conffiles "/etc/accelcal/accelcald.toml\n/etc/accelcal/accelcal-mqtt.toml\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${_deb}/postinst ${_deb}/prerm ${_deb}/postrm
                                       ${_deb}/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)

# /usr/share/doc/accelcal: copyright (machine-readable, cmake/deb/copyright.in) and the Debian
# changelog of this native package (cmake/deb/changelog.in, compressed as policy asks).
configure_file(${CMAKE_CURRENT_LIST_DIR}/deb/copyright.in ${_deb}/copyright @ONLY)
configure_file(${CMAKE_CURRENT_LIST_DIR}/deb/changelog.in ${_deb}/changelog @ONLY)
execute_process(COMMAND gzip -9nc ${_deb}/changelog OUTPUT_FILE ${_deb}/changelog.gz
                COMMAND_ERROR_IS_FATAL ANY)
install(FILES ${_deb}/copyright ${_deb}/changelog.gz
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT deploy)

include(CPack)
