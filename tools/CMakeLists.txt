add_subdirectory(accelcal)
add_subdirectory(accelctl)
