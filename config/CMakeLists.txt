# The documented default configuration, installed as /etc/accelcal/accelcald.toml (a conffile
# of the package). tests/daemon checks that accelcald accepts it.
install(FILES accelcald.toml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/accelcal COMPONENT deploy)
