// The datasheet priors of Model::kAuto in the solver's internal parameters (model_params.hpp):
// N ~ identity (sensitivity and cross-axis tolerances, relative to the nominal sensitivity),
// beta ~ 0 (zero-g offset tolerance in g), gamma ~ 0 and k ~ 0 (the drift tolerances, g per C
// and per C). Raw units have no known zero, so no offset prior (the drift priors stay).
#pragma once

#include "calib/model_params.hpp"
#include "calib/solver_options.hpp"

namespace accelcal::calib {

struct PriorTerms {
  ParamVector mean = make_theta(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  ParamVector inv_std = ParamVector::Zero();  // 0 where a parameter has no prior

  bool any() const { return (inv_std.array() > 0.0).any(); }
  bool has(int j) const { return inv_std(j) > 0.0; }
  double std(int j) const { return 1.0 / inv_std(j); }
};

// Throws accelcal::Error naming the field when a tolerance is not positive or
// sigma_per_tolerance < 1.
void validate(const Priors& priors);

PriorTerms datasheet_prior(const Priors& priors, bool with_offset_prior);

}  // namespace accelcal::calib
