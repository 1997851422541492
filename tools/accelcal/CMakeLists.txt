# One file per subcommand (cmd_*.cpp), each registering itself with command.hpp: a new
# subcommand is one more line in the list.
add_executable(accelcal main.cpp
  cmd_apply.cpp
  cmd_pipeline.cpp
  cmd_probe.cpp
  cmd_read.cpp
  cmd_report.cpp
  cmd_segments.cpp
  cmd_simulate.cpp
  cmd_solve.cpp
  counts_range.cpp)
# accelcal::sensor_sim: `simulate`, and `read`/`probe` on the simulated chip (--simulate).
# accelcal::report: `report` (its renderer, Python, is only run, never linked).
target_link_libraries(accelcal PRIVATE accelcal::core accelcal::calib accelcal::io accelcal::sim
                      accelcal::sensor accelcal::sensor_sim accelcal::report CLI11::CLI11
                      spdlog::spdlog fmt::fmt accelcal_warnings)
install(TARGETS accelcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
