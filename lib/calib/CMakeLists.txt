# The calibration engine: static detector, orientation set, models and priors, Ceres solver,
# covariance and quality, next-best pose. Knows nothing of files, sockets or devices.
add_library(accelcal_calib STATIC
  corrector.cpp
  ellipsoid_fit.cpp
  error_bound.cpp
  error_metric.cpp
  gyro_calibration.cpp
  health_monitor.cpp
  hold_statistics.cpp
  model_params.cpp
  model_selection.cpp
  next_best.cpp
  orientation_set.cpp
  pooled_solve.cpp
  priors.cpp
  quality_gate.cpp
  rate_integrator.cpp
  seed_formulation.cpp
  service_refinement.cpp
  solve_stages.cpp
  solver.cpp
  static_detector.cpp
  stored_uncertainty.cpp)
add_library(accelcal::calib ALIAS accelcal_calib)
target_include_directories(accelcal_calib PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(accelcal_calib PUBLIC accelcal::core Eigen3::Eigen Ceres::ceres
                      PRIVATE fmt::fmt accelcal_warnings)
# Not instrumented in a sanitizer build (ACCELCAL_SANITIZE, root CMakeLists.txt): pure
# computation over Eigen/Ceres that reads no file and no socket, and whose instrumented build
# would be most of the sanitizer stage's time (docs/security.md).
set_target_properties(accelcal_calib PROPERTIES POSITION_INDEPENDENT_CODE ON
                      ACCELCAL_UNINSTRUMENTED ON)
