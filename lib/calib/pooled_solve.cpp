#include "calib/pooled_solve.hpp"

#include <fmt/format.h>

#include <cmath>

namespace accelcal::calib {

KeptHoldVerdict check_hold(const Calibration& cal, const Orientation& hold, double sigmas) {
  KeptHoldVerdict v;
  const double g = cal.gravity_mps2;
  // Readings in g or m/s^2: the noise in g is the reading's noise over its own g.
  const double per_g = cal.input_units == InputUnits::kMps2 ? 1.0 / g : 1.0;
  const Eigen::Vector3d a = cal.apply(hold.mean, hold.temp_c);
  v.residual_mg = (a.norm() - g) / g * 1000.0;
  const Eigen::Vector3d u = hold.mean.normalized();
  const double noise_mg =
      std::sqrt(u.cwiseAbs2().dot(hold.mean_variance())) * per_g * 1000.0;  // along gravity
  const double predicted_mg = cal.predicted_rms_error_mg(hold.temp_c);
  v.spread_mg = std::hypot(noise_mg, std::isfinite(predicted_mg) ? predicted_mg : 0.0);
  if (!std::isfinite(v.residual_mg) || !(std::abs(v.residual_mg) <= sigmas * v.spread_mg)) {
    v.reason = fmt::format(
        "residual {:+.2f} mg under the new solution exceeds {:.0f} x its expected spread {:.2f} mg "
        "at {:.1f} C (the sensor may have been knocked)",
        v.residual_mg, sigmas, v.spread_mg, hold.temp_c);
  } else {
    v.used = true;
  }
  return v;
}

PooledSolve solve_pooled(const std::vector<Orientation>& fresh,
                         const std::vector<Orientation>& kept, const SolverOptions& options,
                         double consistency_sigmas) {
  PooledSolve out;
  out.result = solve(fresh, options);
  if (kept.empty())
    return out;
  std::vector<Orientation> pooled = fresh;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    KeptHoldVerdict v = check_hold(out.result.calibration, kept[i], consistency_sigmas);
    v.index = i;
    if (v.used) {
      pooled.push_back(kept[i]);
      ++out.kept_used;
    }
    out.kept.push_back(std::move(v));
  }
  if (out.kept_used > 0)
    out.result = solve(pooled, options);
  return out;
}

}  // namespace accelcal::calib
