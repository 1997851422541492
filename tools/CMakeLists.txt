add_subdirectory(accelcal)
add_subdirectory(accelctl)
add_subdirectory(mqtt)
# The standard-library Python client: an example of the protocol (docs/protocol.md).
install(PROGRAMS python/accelcal_client.py DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
add_subdirectory(report)
