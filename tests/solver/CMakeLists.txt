add_executable(test_solver
  test_corrector_functors.cpp
  test_cramer_rao.cpp
  test_error_bound.cpp
  test_error_metric.cpp
  test_next_best.cpp
  test_pipeline.cpp
  test_pooled_solve.cpp
  test_priors.cpp
  test_seed_formulation.cpp
  test_solver_recovery.cpp
  test_stored_uncertainty.cpp
  test_temperature.cpp
  test_model_selection.cpp
  test_xsens.cpp)
target_link_libraries(test_solver PRIVATE accelcal::calib accelcal::sim accelcal::io
                      accelcal_test_xsens accelcal_warnings GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_solver PROPERTIES LABELS unit)
