# The calibration engine: static detector, orientation set, models and priors, Ceres solver,
# covariance and quality, next-best pose. Knows nothing of files, sockets or devices.
file(GLOB ACCELCAL_CALIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(accelcal_calib STATIC ${ACCELCAL_CALIB_SOURCES})
add_library(accelcal::calib ALIAS accelcal_calib)
target_include_directories(accelcal_calib PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(accelcal_calib PUBLIC accelcal::core Eigen3::Eigen Ceres::ceres
                      PRIVATE fmt::fmt accelcal_warnings)
set_target_properties(accelcal_calib PROPERTIES POSITION_INDEPENDENT_CODE ON)
