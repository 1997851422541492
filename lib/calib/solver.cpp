#include "calib/solver.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <optional>
#include <string>

#include "calib/ellipsoid_fit.hpp"
#include "calib/error_bound.hpp"
#include "calib/model_selection.hpp"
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
  // Not yet with temperature terms (docs/solver.md#model-selection): the file still says so,
  // so a user sees which form was kept and why.
  if (o.model == Model::kAuto && o.select_model && spec.temperature) {
    ModelSelection m;
    m.kept = Model::kFull;
    m.reason =
        "not selected with temperature terms (holds with temperatures): all 9 terms estimated";
    cal.model_selection = m;
  } else if (o.model == Model::kAuto && o.select_model) {
    // Do the data support the cross-axis terms? (docs/solver.md#model-selection)
    const std::size_t distinct = count_distinct(robust.estimate.theta, holds, o.distinct_angle_deg);
    if (distinct >= kMinDistinctForSelection) {
      const FitSpec six_spec = without_cross_axis(spec);
      RobustFit six = fit_six_terms(holds, robust.estimate, six_spec, o);
      const std::vector<int> groups =
          direction_groups(robust.estimate.theta, holds, kSelectionGroupDeg);
      const LeaveOneOut loo9 = leave_one_out(holds, groups, robust.estimate, spec, o);
      const LeaveOneOut loo6 = leave_one_out(holds, groups, six.estimate, six_spec, o);
      cal.model_selection = choose_model(distinct, &loo6, &loo9);
      if (cal.model_selection->kept == Model::kBiasScale) {
        // The 6-term estimate (cross-axis terms 0) with the 9-term posterior's uncertainty at it:
        // terms the data did not support still count in the predicted error and the guidance,
        // as the datasheet allows them (2 %), and are listed in prior_dominated.
        robust.estimate = six.estimate;
        *robust.pass.theta = six.estimate.theta;
      }
    } else {
      cal.model_selection = choose_model(distinct, nullptr, nullptr);
    }
  }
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

  // A tilt-limited carrier: the directions it can reach, and the predicted error over them.
  std::optional<ReachableCap> cap;
  if (o.reachable_tilt_deg > 0.0 && o.reachable_tilt_deg < 180.0) {
    Eigen::Vector3d up = o.reachable_up;
    for (std::size_t i = 0; i < holds.size() && up.squaredNorm() == 0.0; ++i) {
      if (holds[i].active)
        up = corrected(estimate.theta, holds[i].q, holds[i].dt);
    }
    if (up.squaredNorm() > 0.0) {
      cap = reachable_cap(up, o.reachable_tilt_deg, o.next_best_candidates);
      const Eigen::MatrixXd q = error_weight_over(estimate.theta, spec.free, cap->directions);
      ReachableDirections r;
      r.tilt_deg = o.reachable_tilt_deg;
      r.up = up.normalized();
      r.predicted_rms_error_mg = 1000.0 * std::sqrt(std::max((q * cov.covariance).trace(), 0.0));
      r.predicted_bound_mg = 1000.0 * error_bound_90(q, cov.covariance);
      cal.reachable = r;
    }
  }

  if (o.next_best_candidates > 0) {
    const NextBestPose nb = next_best_guidance(orientations, holds, estimate, cov.covariance, frame,
                                               spec, o, cap ? &*cap : nullptr);
    result.next_best_direction = nb.direction;
    result.next_best_predicted_mg = nb.predicted_rms_mg;
    result.more_poses_help = nb.predicted_rms_mg < (1.0 - o.min_useful_gain) * nb.current_rms_mg;
  }
  return result;
}

}  // namespace accelcal::calib
