// The Levenberg-Marquardt settings every accelcal fit uses (the accelerometer's stages and the
// gyroscope's): dense QR (a dozen parameters at most), tolerances far below what the data
// resolve, so the fit stops on convergence rather than on the iteration limit, one thread (the
// daemon solves on its own worker; a second thread would only contend on a 2-core board), and
// silent (results are reported, not logged by Ceres).
#pragma once

#include <ceres/solver.h>

namespace accelcal::calib {

inline ceres::Solver::Options levenberg_marquardt_options(int max_iterations) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  return so;
}

}  // namespace accelcal::calib
