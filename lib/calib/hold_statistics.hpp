// Per-hold statistics of the norm-form fit at a parameter estimate: residuals, their noise,
// leverage, externally studentised residuals (the leave-one-out test for a bad hold), the
// excess-scatter factor and the information matrix. Internal to the solver; see docs/solver.md.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "calib/model_params.hpp"
#include "calib/priors.hpp"

namespace accelcal::calib {

// One hold as the solver sees it, in normalised units (model_params.hpp).
struct Hold {
  std::size_t input_index = 0;                         // into the caller's orientations
  Eigen::Vector3d q = Eigen::Vector3d::Zero();         // normalised mean (g)
  Eigen::Vector3d mean_var = Eigen::Vector3d::Zero();  // variance of the mean per axis (g^2)
  double dt = 0.0;  // temperature - T0 (C); 0 without temperature terms
  bool active = true;
  std::string reject_reason;
};

inline constexpr double kMinResidualSigma = 1e-6;  // g: guards a hold with zero variance

// |D N (q - beta - gamma dt)| - 1 (g).
double norm_residual(const ParamVector& theta, const Eigen::Vector3d& q, double dt = 0.0);
// Standard deviation (g) of that residual from the hold's own noise: sqrt(n^T diag(var) n),
// n = (D N)^T u with u the corrected direction.
double residual_sigma(const ParamVector& theta, const Hold& h);

// Fisher information of the active holds' residuals (weights 1 / sigma[i]^2) over the free
// parameters, plus the prior's information when `prior` is given.
Eigen::MatrixXd information_matrix(const ParamVector& theta, const std::vector<Hold>& holds,
                                   const std::vector<double>& sigma, const std::vector<int>& free,
                                   const PriorTerms* prior);

struct HoldStatistics {
  std::vector<double> residual;     // g
  std::vector<double> sigma;        // g, the hold's own noise (not scaled)
  std::vector<double> studentised;  // externally studentised residual; 0 when untestable
  // >= 1: sqrt(RSS / dof) when the residuals exceed their noise significantly, else 1.
  double scatter = 1.0;
};

HoldStatistics measure_holds(const ParamVector& theta, const std::vector<Hold>& holds,
                             const std::vector<int>& free, const PriorTerms* prior);

// Distinct orientations among the active holds: greedy clustering of the corrected directions
// within `angle_deg`.
std::size_t count_distinct(const ParamVector& theta, const std::vector<Hold>& holds,
                           double angle_deg);

}  // namespace accelcal::calib
