// The quality gate: whether a solved calibration may be used, and if not, why (the first failed
// check, in words an operator can act on).
#pragma once

#include <Eigen/Core>
#include <string>

#include "accelcal/calibration.hpp"
#include "calib/solver_options.hpp"

namespace accelcal::calib {

struct GateInputs {
  bool converged = false;
  bool covariance_ok = false;
  std::size_t orientations = 0;      // accepted, distinct
  std::size_t min_orientations = 0;  // what the model needs
  double residual_rms_mg = 0.0;
  Eigen::Vector3d relative_scale = Eigen::Vector3d::Ones();  // diag(M) / nominal
};

// Empty string when every check passes.
std::string gate_reason(const GateInputs& in, const SolverOptions& options);

}  // namespace accelcal::calib
