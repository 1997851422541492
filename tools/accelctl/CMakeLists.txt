# accelctl: the command-line client of accelcald (links only lib/protocol and lib/io, never the
# daemon's folder).
add_executable(accelctl main.cpp commands.cpp calibrate.cpp format.cpp)
target_link_libraries(accelctl PRIVATE accelcal::protocol accelcal::io CLI11::CLI11 fmt::fmt
                      accelcal_warnings)
install(TARGETS accelctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
