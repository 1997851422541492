#include "calib/service_refinement.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace accelcal::calib {

long temperature_bucket(double temp_c, double temp_bucket_c) {
  return static_cast<long>(std::floor(temp_c / temp_bucket_c));
}

bool adds_coverage(const Orientation& hold, std::span<const Orientation> kept,
                   const RefineOptions& options) {
  if (!(hold.mean.norm() > 0.0))
    return false;
  const double cos_limit = std::cos(options.distinct_angle_deg * std::numbers::pi / 180.0);
  const Eigen::Vector3d up = hold.mean.normalized();
  for (const Orientation& k : kept) {
    if (!(k.mean.norm() > 0.0) || up.dot(k.mean.normalized()) < cos_limit)
      continue;
    if (!std::isfinite(hold.temp_c) || !std::isfinite(k.temp_c))
      return false;
    if (temperature_bucket(hold.temp_c, options.temp_bucket_c) ==
        temperature_bucket(k.temp_c, options.temp_bucket_c))
      return false;
  }
  return true;
}

namespace {

std::string at(double temp_c) {
  return std::isfinite(temp_c) ? fmt::format("at {:.1f} C", temp_c)
                               : std::string("(no temperature)");
}

}  // namespace

RefineVerdict judge_refinement(const SolveResult& candidate, const Calibration& current,
                               double temp_c, const RefineOptions& options) {
  RefineVerdict v;
  const Calibration& cand = candidate.calibration;
  // Over the directions a tilt-limited carrier can reach (predicted_rms_error_reachable_mg): the
  // windows come from where it rests.
  v.current_mg = current.predicted_rms_error_reachable_mg(temp_c);
  v.candidate_mg = cand.predicted_rms_error_reachable_mg(temp_c);
  if (!candidate.accepted) {
    v.why = "the solver's quality gate refused it: " + candidate.reason;
    return v;
  }
  // The session's gate, at the calibration's own reference temperature: a calibration used far
  // from it may predict more there and still be the better one to use.
  const double cand_gated = cand.predicted_rms_error_reachable_mg(NAN);
  if (!(cand_gated <= options.max_predicted_error_mg)) {
    v.why = fmt::format("it predicts {:.2f} mg, above max_predicted_error_mg {:.2f}", cand_gated,
                        options.max_predicted_error_mg);
    return v;
  }
  // +inf (unbounded) for the stored one: any bounded prediction is an improvement.
  if (!(v.candidate_mg < (1.0 - options.min_improvement) * v.current_mg)) {
    v.why = fmt::format("it predicts {:.2f} mg {} against the stored {:.2f} mg: not {:.0f} % lower",
                        v.candidate_mg, at(temp_c), v.current_mg, 100.0 * options.min_improvement);
    return v;
  }
  const double reference = current.temperature ? current.temperature->reference_c : temp_c;
  const double current_ref = current.predicted_rms_error_reachable_mg(reference);
  const double candidate_ref = cand.predicted_rms_error_reachable_mg(reference);
  if (std::isfinite(current_ref) &&
      !(candidate_ref <= (1.0 + options.min_improvement) * current_ref)) {
    v.why = fmt::format("it predicts {:.2f} mg {} where the stored one was made, against {:.2f} mg",
                        candidate_ref, at(reference), current_ref);
    return v;
  }
  v.replace = true;
  v.why = fmt::format("predicted error {} {:.2f} -> {:.2f} mg ({:.2f} -> {:.2f} mg {}), {} holds",
                      at(temp_c), v.current_mg, v.candidate_mg, current_ref, candidate_ref,
                      at(reference), cand.quality.orientations);
  return v;
}

}  // namespace accelcal::calib
