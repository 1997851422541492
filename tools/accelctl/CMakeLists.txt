# accelctl: the command-line client of accelcald (links lib/protocol, lib/io, lib/calib for the
# one achieved-error measure of `show --truth`, and lib/report for `report`; never the daemon's
# folder).
add_executable(accelctl main.cpp commands.cpp calibrate.cpp format.cpp report.cpp)
target_link_libraries(accelctl PRIVATE accelcal::protocol accelcal::io accelcal::calib
                      accelcal::report CLI11::CLI11 fmt::fmt accelcal_warnings)
install(TARGETS accelctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
