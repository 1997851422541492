# The socket protocol: message types, their JSON codec and a small client connection. Used by
# the daemon, accelctl and third-party C++ clients (find_package(accelcal), accelcal::protocol;
# cmake/export.cmake installs it).
add_library(accelcal_protocol STATIC
  binary_sample.cpp
  codec.cpp
  command.cpp
  connection.cpp
  messages.cpp
  sample_ring.cpp
  sample_time.cpp)
add_library(accelcal::protocol ALIAS accelcal_protocol)
target_include_directories(accelcal_protocol PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib>
                           $<INSTALL_INTERFACE:${ACCELCAL_INSTALL_INCLUDEDIR}>)
target_link_libraries(accelcal_protocol PUBLIC accelcal::core nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt $<BUILD_INTERFACE:accelcal_warnings>)
set_target_properties(accelcal_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME protocol)
install(FILES binary_sample.hpp codec.hpp command.hpp connection.hpp messages.hpp sample_ring.hpp
              sample_time.hpp
        DESTINATION ${ACCELCAL_INSTALL_INCLUDEDIR}/protocol COMPONENT dev)
