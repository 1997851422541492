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

// "too few distinct orientations: 2 (model 'auto' needs at least 3)".
std::string too_few_reason(std::size_t orientations, std::size_t needed, Model model);

// Empty string when every check passes. Order: convergence, rank, distinct orientations,
// residual, scale (a rank-deficient fit can wander into a degenerate solution, so its cause is
// named before the symptoms).
std::string gate_reason(const GateInputs& in, const SolverOptions& options);

}  // namespace accelcal::calib
