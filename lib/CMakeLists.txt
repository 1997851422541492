# The library rooms, each after the rooms it links.
add_subdirectory(core)
add_subdirectory(calib)
add_subdirectory(sim)
add_subdirectory(sensor)
add_subdirectory(io)
add_subdirectory(protocol)
add_subdirectory(report)
