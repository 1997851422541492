# Debian packages (CPack DEB) for amd64 and arm64: `cpack -G DEB` in a build configured with
# -DCMAKE_INSTALL_PREFIX=/usr (tools/ci/cross-arm64.sh --package does it for arm64).
#
# Dependencies are not written by hand: dpkg-shlibdeps reads the libraries each binary links
# and names the packages of the Debian release the package is built on, so a build on Debian 12
# depends on libgpiod2, libceres3, libfmt9, ... and one on Debian 13 on libgpiod3, libceres4,
# libfmt10, ... Build the package on (or for) the release it is installed on.
# The maintainer scripts create the user and directories and enable nothing.

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME accelcal)
set(CPACK_PACKAGE_VENDOR accelcal)
set(CPACK_PACKAGE_CONTACT "accelcal maintainers <accelcal@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Field calibration of MPU6050 accelerometers (daemon and tools)")
set(CPACK_PACKAGE_DESCRIPTION
    "accelcald reads an MPU6050 over I2C, calibrates it in the field while the operator turns \
it through static poses (scale, cross-axis and offset, solved with Ceres), and serves \
corrected acceleration to local programs on a Unix socket. accelctl is its client, accelcal \
calibrates recorded data offline.")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
# As Debian's own CMake packages are configured (dh_auto_configure): everything under /usr but
# the configuration, which goes to /etc (a relative CMAKE_INSTALL_SYSCONFDIR would be /usr/etc).
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr" OR NOT CMAKE_INSTALL_SYSCONFDIR STREQUAL "/etc")
  message(STATUS "packaging: for a Debian package configure with -DCMAKE_INSTALL_PREFIX=/usr "
                 "-DCMAKE_INSTALL_SYSCONFDIR=/etc (now ${CMAKE_INSTALL_PREFIX}, "
                 "${CMAKE_INSTALL_SYSCONFDIR})")
endif()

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

# Maintainer scripts and the configuration file kept across upgrades.
get_property(ACCELCAL_STATE_DIR GLOBAL PROPERTY ACCELCAL_STATE_DIR)
get_property(_socket GLOBAL PROPERTY ACCELCAL_SOCKET_PATH)
get_filename_component(ACCELCAL_RUNTIME_DIR "${_socket}" DIRECTORY)
set(ACCELCAL_SYSUSERS_NAME accelcal.conf)
set(ACCELCAL_TMPFILES_NAME accelcal.conf)
set(_deb ${PROJECT_BINARY_DIR}/deb-control)
configure_file(${CMAKE_CURRENT_LIST_DIR}/deb/postinst.in ${_deb}/postinst @ONLY)
configure_file(${CMAKE_CURRENT_LIST_DIR}/deb/prerm ${_deb}/prerm COPYONLY)
configure_file(${CMAKE_CURRENT_LIST_DIR}/deb/postrm.in ${_deb}/postrm @ONLY)
file(WRITE ${_deb}/conffiles "${CMAKE_INSTALL_FULL_SYSCONFDIR}/accelcal/accelcald.toml\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${_deb}/postinst ${_deb}/prerm ${_deb}/postrm
                                       ${_deb}/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)

include(CPack)
