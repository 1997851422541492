add_library(accelcal_core STATIC
  alignment.cpp
  calibration.cpp
  calibration_summary.cpp
  device_access.cpp
  error.cpp
  gravity.cpp
  json_text.cpp)
add_library(accelcal::core ALIAS accelcal_core)
target_include_directories(accelcal_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib/include>
                           $<INSTALL_INTERFACE:${ACCELCAL_INSTALL_INCLUDEDIR}>)
# nlohmann_json: accelcal/json_text.hpp, the one parser entry for JSON from outside.
target_link_libraries(accelcal_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                      PRIVATE $<BUILD_INTERFACE:accelcal_warnings>)
set_target_properties(accelcal_core PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME core)
# Installed for C++ clients of the daemon (find_package(accelcal), cmake/export.cmake).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/accelcal
        DESTINATION ${ACCELCAL_INSTALL_INCLUDEDIR} COMPONENT dev)
