# The installed C++ interface: a program finds it with find_package(accelcal) and links
# accelcal::protocol (the socket protocol: codec, Connection, SampleRingReader) and
# accelcal::core. Headers go under include/accelcal/ (ACCELCAL_INSTALL_INCLUDEDIR), so they are
# included as "protocol/connection.hpp" and "accelcal/unique_fd.hpp", as inside the project.
# tests/install builds a small client against an installed tree.
include(CMakePackageConfigHelpers)
set(ACCELCAL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/accelcal)

install(TARGETS accelcal_core accelcal_protocol EXPORT accelcalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(EXPORT accelcalTargets NAMESPACE accelcal:: DESTINATION ${ACCELCAL_CMAKE_DIR}
        COMPONENT dev)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/accelcalConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/accelcalConfig.cmake
                              INSTALL_DESTINATION ${ACCELCAL_CMAKE_DIR})
# 0.x: a minor version may change the protocol's C++ types.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/accelcalConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/accelcalConfig.cmake
              ${PROJECT_BINARY_DIR}/accelcalConfigVersion.cmake
        DESTINATION ${ACCELCAL_CMAKE_DIR} COMPONENT dev)
