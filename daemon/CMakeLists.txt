# accelcald: the daemon. Its own code is built as a library (accelcald_core) so the tests and
# benchmarks can link the pieces; main.cpp is the program. daemon/gpio (the button, LED and
# data-ready line over libgpiod) comes first: the core links it. accelcald_control is the
# session's control vocabulary (session_control.hpp), shared by the core and the GPIO probe.
add_library(accelcald_control STATIC session_control.cpp)
target_include_directories(accelcald_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(accelcald_control PRIVATE accelcal_warnings)
add_subdirectory(gpio)

add_library(accelcald_core STATIC
  carrier_level.cpp
  config.cpp
  daemon.cpp
  event_loop.cpp
  gpio_link.cpp
  loop_sources.cpp
  peer_access.cpp
  sensor_input.cpp
  server.cpp
  service_refiner.cpp
  session.cpp
  session_clock.cpp
  session_solver.cpp
  sim_sensor.cpp
  socket_batch.cpp
  solver_worker.cpp
  systemd_notify.cpp)
target_include_directories(accelcald_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib)
target_compile_definitions(accelcald_core PUBLIC ACCELCAL_VERSION="${PROJECT_VERSION}")
# accelcal::sensor_sim: the simulated sensor ([sensor] simulate = true) is a feature of the
# daemon itself (trying it without hardware, the demo, every integration test), not a test hook.
target_link_libraries(accelcald_core
  PUBLIC accelcald_control accelcal::protocol accelcal::core accelcal::calib accelcal::sensor accelcal::sensor_sim
         accelcal::io accelcal::gpio PkgConfig::TOMLPP PkgConfig::SYSTEMD spdlog::spdlog fmt::fmt
  PRIVATE accelcal_warnings)
if(ACCELCAL_WITH_IO_URING)
  target_link_libraries(accelcald_core PRIVATE PkgConfig::LIBURING)
  target_compile_definitions(accelcald_core PRIVATE ACCELCALD_HAVE_IO_URING=1)
endif()

add_executable(accelcald main.cpp)
target_link_libraries(accelcald PRIVATE accelcald_core CLI11::CLI11 accelcal_warnings)
install(TARGETS accelcald RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
