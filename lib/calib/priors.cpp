#include "calib/priors.hpp"

#include <cmath>
#include <string>

#include "accelcal/error.hpp"

namespace accelcal::calib {

namespace {
void require_positive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw Error(std::string("SolverOptions.priors.") + field,
                "must be a positive finite number, got " + std::to_string(v));
}
}  // namespace

void validate(const Priors& priors) {
  require_positive(priors.sensitivity_tolerance, "sensitivity_tolerance");
  require_positive(priors.cross_axis_tolerance, "cross_axis_tolerance");
  for (int k = 0; k < 3; ++k) {
    require_positive(priors.offset_tolerance_mg(k), "offset_tolerance_mg");
    require_positive(priors.offset_drift_tolerance_mg_per_c(k), "offset_drift_tolerance_mg_per_c");
  }
  require_positive(priors.scale_drift_tolerance_per_c, "scale_drift_tolerance_per_c");
  if (!(priors.sigma_per_tolerance >= 1.0) || !std::isfinite(priors.sigma_per_tolerance))
    throw Error("SolverOptions.priors.sigma_per_tolerance",
                "must be >= 1 (a tolerance is at least one standard deviation), got " +
                    std::to_string(priors.sigma_per_tolerance));
}

PriorTerms datasheet_prior(const Priors& priors, bool with_offset_prior) {
  PriorTerms p;
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c)
      p.inv_std(kNIndex[r][c]) =
          1.0 / (r == c ? priors.sensitivity_std() : priors.cross_axis_std());
    if (with_offset_prior)
      p.inv_std(kBetaIndex + r) = 1000.0 / priors.offset_std_mg()(r);
    // The drift in g per C is known from the datasheet once the scale is, even in raw units.
    p.inv_std(kGammaIndex + r) = 1000.0 / priors.offset_drift_std_mg_per_c()(r);
    p.inv_std(kKIndex + r) = 1.0 / priors.scale_drift_std_per_c();
  }
  return p;
}

}  // namespace accelcal::calib
