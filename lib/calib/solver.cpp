#include "calib/solver.hpp"

#include <ctime>
#include <optional>
#include <string>

#include "calib/ellipsoid_fit.hpp"
#include "calib/quality_gate.hpp"
#include "calib/solve_stages.hpp"

namespace accelcal::calib {

namespace {

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

SolveResult solve(const std::vector<Orientation>& orientations, const SolverOptions& o) {
  validate(o);
  SolveResult result;
  Calibration& cal = result.calibration;
  cal.model = o.model;
  cal.input_units = o.units;
  cal.gravity_mps2 = o.gravity_mps2;
  cal.created_utc = utc_now_iso8601();

  ScreenedInput input = screen_orientations(orientations);
  cal.orientations = std::move(input.records);
  std::vector<Hold> holds = std::move(input.holds);

  std::vector<Eigen::Vector3d> means;
  for (const auto& h : holds)
    means.push_back(h.q);
  const std::optional<EllipsoidFit> fit = fit_ellipsoid(means);
  const bool raw = o.units == InputUnits::kRaw;
  const bool offset_prior = !raw;
  const TemperatureChoice temperature = choose_temperature(holds, orientations, o, offset_prior);
  result.temperature_note = temperature.note;
  const std::size_t needed = min_orientations(o.model, offset_prior, temperature.estimate);
  const InputFrame frame = input_frame(o, fit);

  GateInputs gate;
  gate.min_orientations = needed;
  gate.orientations = holds.size();
  if (holds.size() < needed || (raw && !fit)) {
    result.reason = holds.size() < needed
                        ? too_few_reason(holds.size(), needed, o.model)
                        : "raw units: the orientations do not fit an ellipsoid (need >= 4 "
                          "distinct, non-coplanar orientations)";
    cal.matrix = frame.matrix(make_theta(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()));
    cal.bias = frame.center;
    return result;
  }
  for (auto& h : holds) {
    h.q = frame.normalise(h.q);
    h.mean_var *= frame.kappa * frame.kappa;
  }

  const FitSpec spec = fit_spec(o.model, o.priors, offset_prior, temperature.estimate);
  const Estimate start =
      fit_from_starts(holds, start_candidates(holds, frame, fit, o.model), spec, o);
  Rejection rejection = reject_outliers(std::move(holds), start, spec, needed, o);
  holds = std::move(rejection.holds);
  RobustFit robust = robust_fit(holds, std::move(rejection.estimate), spec, o);
  const Estimate& estimate = robust.estimate;
  const CovarianceEstimate cov = estimate_covariance(robust.pass, holds, estimate, spec);

  write_estimate(cal, estimate.theta, cov.covariance, frame, spec);
  write_temperature(cal, estimate.theta, cov.covariance, frame, spec, holds, orientations,
                    temperature.reference_c);
  write_records(cal, holds, estimate.theta);
  cal.quality.converged = estimate.converged;
  cal.quality.iterations = estimate.iterations;
  cal.quality.condition_number = cov.condition_number;
  cal.quality.orientations = count_distinct(estimate.theta, holds, o.distinct_angle_deg);
  cal.quality.predicted_rms_error_mg =
      predicted_rms_error_mg(estimate.theta, spec.free, cov.covariance);

  gate.converged = estimate.converged;
  gate.covariance_ok = cov.determined;
  gate.orientations = cal.quality.orientations;
  gate.residual_rms_mg = cal.quality.residual_rms_mg;
  gate.relative_scale = n_matrix(estimate.theta).diagonal();
  result.reason = gate_reason(gate, o);
  result.accepted = result.reason.empty();

  if (o.next_best_candidates > 0) {
    const NextBestPose nb =
        next_best_guidance(orientations, holds, estimate, cov.covariance, frame, spec, o);
    result.next_best_direction = nb.direction;
    result.next_best_predicted_mg = nb.predicted_rms_mg;
  }
  return result;
}

}  // namespace accelcal::calib
