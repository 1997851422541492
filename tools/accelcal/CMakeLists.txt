# One file per subcommand (cmd_*.cpp), each registering itself with command.hpp.
file(GLOB ACCELCAL_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(accelcal main.cpp ${ACCELCAL_COMMAND_SOURCES})
target_link_libraries(accelcal PRIVATE accelcal_warnings accelcal::core CLI11::CLI11 spdlog::spdlog
                      fmt::fmt)
# Rooms the subcommands use; linked only once they exist so rooms can land one by one.
foreach(lib accelcal_calib accelcal_io accelcal_sim accelcal_sensor)
  if(TARGET ${lib})
    target_link_libraries(accelcal PRIVATE ${lib})
  endif()
endforeach()
install(TARGETS accelcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
