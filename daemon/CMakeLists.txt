# accelcald: the daemon. Its own code is daemon/*.cpp (built as a library so the tests and
# benchmarks can link the pieces); deploy's systemd_*.cpp are picked up by the same glob.
# Sub-folders with a CMakeLists.txt are added first (cmake/add_rooms.cmake), daemon/gpio
# (engineer "gpio") before any other, since the core below checks for its target;
# gpio_link.cpp wires it in when it builds.
accelcal_add_rooms(FIRST gpio)

file(GLOB ACCELCALD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM ACCELCALD_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(accelcald_core STATIC ${ACCELCALD_SOURCES})
target_include_directories(accelcald_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib)
target_compile_definitions(accelcald_core PUBLIC ACCELCAL_VERSION="${PROJECT_VERSION}")
target_link_libraries(accelcald_core
  PUBLIC accelcal::protocol accelcal::core PkgConfig::TOMLPP spdlog::spdlog fmt::fmt
  PRIVATE accelcal_warnings)
foreach(lib accelcal_calib accelcal_sensor accelcal_sim accelcal_io)
  if(TARGET ${lib})
    target_link_libraries(accelcald_core PUBLIC ${lib})
  endif()
endforeach()
if(TARGET PkgConfig::SYSTEMD)
  target_link_libraries(accelcald_core PUBLIC PkgConfig::SYSTEMD)
  target_compile_definitions(accelcald_core PUBLIC ACCELCALD_HAVE_SYSTEMD=1)
endif()

if(TARGET PkgConfig::LIBURING)
  target_link_libraries(accelcald_core PUBLIC PkgConfig::LIBURING)
  target_compile_definitions(accelcald_core PRIVATE ACCELCALD_HAVE_IO_URING=1)
endif()

if(TARGET accelcal_gpio)
  target_link_libraries(accelcald_core PUBLIC accelcal_gpio)
  target_compile_definitions(accelcald_core PRIVATE ACCELCALD_HAVE_GPIO=1)
endif()

add_executable(accelcald main.cpp)
target_link_libraries(accelcald PRIVATE accelcald_core CLI11::CLI11 accelcal_warnings)
install(TARGETS accelcald RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
