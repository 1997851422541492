#include "calib/stored_uncertainty.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "calib/hold_statistics.hpp"

namespace accelcal::calib {

namespace {

struct Recovered {
  ParamVector theta;
  InputFrame frame;
  std::optional<TemperatureModel> temperature;
};

// kappa = mean(diag M) / g keeps N near identity; c = b puts beta at zero (see the header).
Recovered recover(const Calibration& cal) {
  Recovered r;
  r.frame.gravity_mps2 = cal.gravity_mps2;
  r.frame.kappa = cal.matrix.diagonal().mean() / cal.gravity_mps2;
  r.frame.center = cal.bias;
  const Eigen::Matrix3d n = cal.matrix / (cal.gravity_mps2 * r.frame.kappa);
  const Eigen::Matrix3d upper = n.triangularView<Eigen::Upper>().toDenseMatrix();
  r.temperature = cal.temperature;
  if (cal.temperature)
    r.theta = make_theta(upper, Eigen::Vector3d::Zero(),
                         cal.temperature->bias_per_c * r.frame.kappa, cal.temperature->scale_per_c);
  else
    r.theta = make_theta(upper, Eigen::Vector3d::Zero());
  return r;
}

Hold as_hold(const Recovered& r, const OrientationRecord& o) {
  const InputFrame& frame = r.frame;
  Hold h;
  h.q = frame.normalise(o.mean);
  if (r.temperature && std::isfinite(o.temp_c))
    h.dt = r.temperature->delta(o.temp_c);
  h.mean_var = o.variance * frame.kappa * frame.kappa /
               static_cast<double>(std::max<std::size_t>(o.samples, 1));
  h.active = !o.rejected;
  return h;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Covariance (g^2) of the corrected reading's error when the specific force points along `up`.
Eigen::Matrix3d error_covariance(const StoredUncertainty& s, const Eigen::Vector3d& up) {
  const Eigen::Matrix<double, 3, kNumParams> a = correction_jacobian(s.theta, up.normalized());
  Eigen::MatrixXd af(3, static_cast<Eigen::Index>(s.free.size()));
  for (std::size_t i = 0; i < s.free.size(); ++i)
    af.col(static_cast<Eigen::Index>(i)) = a.col(s.free[i]);
  return af * s.covariance * af.transpose();
}

}  // namespace

std::optional<StoredUncertainty> stored_uncertainty(const Calibration& cal) {
  const auto k = static_cast<Eigen::Index>(cal.parameter_names.size());
  if (k == 0 || cal.covariance.rows() != k || cal.covariance.cols() != k ||
      !cal.covariance.allFinite())
    return std::nullopt;
  const Recovered r = recover(cal);
  StoredUncertainty s{r.theta, r.frame, {}, Eigen::MatrixXd(k, k), r.temperature};
  for (const std::string& name : cal.parameter_names) {
    const auto it = std::find(kParamNames.begin(), kParamNames.end(), name);
    if (it == kParamNames.end())
      return std::nullopt;
    s.free.push_back(static_cast<int>(it - kParamNames.begin()));
  }
  const ParamVector scale = r.frame.output_scale();
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index j = 0; j < k; ++j)
      s.covariance(i, j) = cal.covariance(i, j) / (scale(s.free[static_cast<std::size_t>(i)]) *
                                                   scale(s.free[static_cast<std::size_t>(j)]));
  }
  return s;
}

double predicted_error_mg(const StoredUncertainty& s, const Eigen::Vector3d& up) {
  return 1000.0 * std::sqrt(std::max(error_covariance(s, up).trace(), 0.0));
}

double predicted_tilt_error_mg(const StoredUncertainty& s, const Eigen::Vector3d& up) {
  const Eigen::Vector3d u = up.normalized();
  const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - u * u.transpose();
  return 1000.0 * std::sqrt(std::max((across * error_covariance(s, up) * across).trace(), 0.0));
}

double predicted_rms_error_mg(const StoredUncertainty& s) {
  return predicted_rms_error_mg(s.theta, s.free, s.covariance);
}

HoldFit hold_fit(const Calibration& cal, const OrientationRecord& o) {
  const Recovered r = recover(cal);
  const Hold h = as_hold(r, o);
  HoldFit fit;
  fit.residual_mg = 1000.0 * norm_residual(r.theta, h.q, h.dt);
  fit.noise_mg = 1000.0 * residual_sigma(r.theta, h);
  fit.up = cal.apply(o.mean, o.temp_c).normalized();
  return fit;
}

NextBestPose stored_next_best(const Calibration& cal, const StoredUncertainty& s, int candidates) {
  if (cal.orientations.empty())
    return {};
  const Recovered r{s.theta, s.frame, s.temperature};
  std::vector<Hold> holds;
  std::vector<double> var[3];
  std::vector<double> samples;
  for (const OrientationRecord& o : cal.orientations) {
    holds.push_back(as_hold(r, o));
    for (int a = 0; a < 3; ++a)
      var[a].push_back(o.variance(a) * s.frame.kappa * s.frame.kappa);
    samples.push_back(static_cast<double>(o.samples));
  }
  // The solver scales every hold's noise by the excess scatter of the residuals; the leverages
  // measure_holds also computes are not needed here, so no prior is passed.
  const double scatter = measure_holds(s.theta, holds, s.free, nullptr).scatter;
  const double n_next = median(samples);
  Eigen::Matrix3d noise = Eigen::Matrix3d::Zero();
  for (int a = 0; a < 3; ++a)
    noise(a, a) = std::max(median(var[a]) / n_next, kMinResidualSigma * kMinResidualSigma) *
                  scatter * scatter;
  if (cal.reachable && cal.reachable->up.squaredNorm() > 0.0) {
    // A tilt-limited carrier: the solver proposes only directions it can reach and lowers the
    // error over them; the same cap, candidates and weight here.
    const ReachableCap cap = reachable_cap(cal.reachable->up, cal.reachable->tilt_deg, candidates);
    return next_best_orientation(s.theta, s.free, s.covariance, noise, cap.candidates,
                                 error_weight_over(s.theta, s.free, cap.directions));
  }
  return next_best_orientation(s.theta, s.free, s.covariance, noise, candidates);
}

}  // namespace accelcal::calib
