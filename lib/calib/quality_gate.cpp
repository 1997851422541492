#include "calib/quality_gate.hpp"

#include <cstdio>

namespace accelcal::calib {

namespace {
std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}
}  // namespace

std::string too_few_reason(std::size_t orientations, std::size_t needed, Model model) {
  return "too few distinct orientations: " + std::to_string(orientations) + " (model '" +
         to_string(model) + "' needs at least " + std::to_string(needed) + ")";
}

std::string gate_reason(const GateInputs& in, const SolverOptions& options) {
  // A fit that did not converge with fewer distinct orientations than parameters failed
  // because of the count: say that, it tells the operator what to do. A converged fit that is
  // rank-deficient is named as such first, since its collapsed directions undercount.
  if (!in.converged) {
    return in.orientations < in.min_orientations
               ? too_few_reason(in.orientations, in.min_orientations, options.model)
               : "the solver did not converge";
  }
  if (!in.covariance_ok)
    return "the orientations do not determine every parameter (rank-deficient): hold tilted poses";
  if (in.orientations < in.min_orientations)
    return too_few_reason(in.orientations, in.min_orientations, options.model);
  if (in.residual_rms_mg > options.max_residual_rms_mg) {
    return format("residual too large: %.2f mg rms (limit %.2f mg)", in.residual_rms_mg,
                  options.max_residual_rms_mg);
  }
  for (int k = 0; k < 3; ++k) {
    const double s = in.relative_scale(k);
    if (!(s >= options.min_scale && s <= options.max_scale)) {
      return format("scale of axis %.0f is %.3f of nominal (allowed %.2f", k, s,
                    options.min_scale) +
             format(" to %.2f)", options.max_scale);
    }
  }
  return {};
}

}  // namespace accelcal::calib
