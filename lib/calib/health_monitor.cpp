#include "calib/health_monitor.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "accelcal/error.hpp"

namespace accelcal::calib {

const char* to_string(HealthVerdict v) {
  switch (v) {
    case HealthVerdict::kOk:
      return "ok";
    case HealthVerdict::kDegraded:
      return "degraded";
    case HealthVerdict::kRecalibrate:
      return "recalibrate";
  }
  return "?";
}

HealthMonitor::HealthMonitor(HealthOptions options, DetectorOptions detector)
    : options_(options), detector_(detector) {
  if (!(options_.window_s > 0.0) || !(options_.degraded_sigmas > 0.0) ||
      !(options_.recalibrate_sigmas >= options_.degraded_sigmas) ||
      options_.recalibrate_windows < 1 || !(options_.max_predicted_error_mg > 0.0))
    throw Error("health options",
                "window_s, degraded_sigmas and max_predicted_error_mg must be positive, "
                "recalibrate_sigmas >= degraded_sigmas, recalibrate_windows >= 1");
}

void HealthMonitor::set_calibration(std::optional<Calibration> calibration) {
  calibration_ = std::move(calibration);
  high_windows_ = 0;
  restart_window();
}

void HealthMonitor::restart_window() {
  n_ = 0;
  sum_.setZero();
  sum_sq_.setZero();
  rate_sum_.setZero();
  rate_n_ = 0;
  temp_sum_ = 0.0;
  temp_n_ = 0;
}

std::optional<HealthReport> HealthMonitor::push(const Sample& sample, const Eigen::Vector3d* rate) {
  // The detector segments the stream; only its "still" state matters here (a hold that lasts
  // forever never ends as a segment).
  (void)detector_.push(sample);
  if (!detector_.progress().still || !sample.v.allFinite()) {
    restart_window();
    return std::nullopt;
  }
  if (n_ == 0) {
    ref_ = sample.v;
    start_t_s_ = sample.t_s;
  }
  ++n_;
  const Eigen::Vector3d d = sample.v - ref_;
  sum_ += d;
  sum_sq_ += d.cwiseProduct(d);
  if (rate != nullptr && rate->allFinite()) {
    rate_sum_ += *rate;
    ++rate_n_;
  }
  if (std::isfinite(sample.temp_c)) {
    temp_sum_ += sample.temp_c;
    ++temp_n_;
  }
  last_t_s_ = sample.t_s;
  if (last_t_s_ - start_t_s_ < options_.window_s)
    return std::nullopt;
  HealthReport report = evaluate();
  restart_window();
  return report;
}

HealthReport HealthMonitor::evaluate() {
  HealthReport r;
  const double n = static_cast<double>(n_);
  const Eigen::Vector3d mean = ref_ + sum_ / n;
  r.samples = n_;
  r.t_s = last_t_s_;
  r.temp_c = temp_n_ > 0 ? temp_sum_ / static_cast<double>(temp_n_)
                         : std::numeric_limits<double>::quiet_NaN();
  const Calibration cal = calibration_ ? *calibration_ : Calibration::nominal(InputUnits::kG);
  const double g = cal.gravity_mps2;
  const Eigen::Vector3d a = cal.apply(mean, r.temp_c);
  r.up = a.normalized();
  if (rate_n_ > 0)
    r.rate_mean = rate_sum_ / static_cast<double>(rate_n_);
  r.hold.mean = mean;
  r.hold.variance =
      n > 1.0 ? Eigen::Vector3d(((sum_sq_ - sum_.cwiseProduct(sum_) / n) / (n - 1.0)).cwiseMax(0.0))
              : Eigen::Vector3d::Zero();
  r.hold.samples = n_;
  r.hold.segments = 1;
  r.hold.temp_c = r.temp_c;
  r.hold.first_t_s = start_t_s_;
  r.hold.last_t_s = last_t_s_;
  r.residual_mg = (a.norm() - g) / g * 1000.0;
  // Over the directions a tilt-limited carrier can reach: it rests in them.
  r.predicted_error_mg = calibration_ ? cal.predicted_rms_error_reachable_mg(r.temp_c) : 0.0;
  const double noise_mg = detector_.noise_rms() / std::sqrt(n) * 1000.0;
  const double projected_mg = std::isfinite(r.predicted_error_mg)
                                  ? r.predicted_error_mg / std::sqrt(3.0)
                                  : std::numeric_limits<double>::infinity();
  r.spread_mg = std::hypot(noise_mg, projected_mg);
  const double z = std::abs(r.residual_mg) / r.spread_mg;
  const std::string temp = std::isfinite(r.temp_c) ? fmt::format("{:.1f} C", r.temp_c)
                                                   : std::string("unknown temperature");
  if (!calibration_) {
    high_windows_ = 0;
    r.verdict = HealthVerdict::kRecalibrate;
    r.why = fmt::format("no calibration in use (|a| - g is {:+.1f} mg uncorrected)", r.residual_mg);
    return r;
  }
  high_windows_ = z > options_.recalibrate_sigmas ? high_windows_ + 1 : 0;
  if (high_windows_ >= options_.recalibrate_windows) {
    r.verdict = HealthVerdict::kRecalibrate;
    r.why = fmt::format(
        "residual {:+.2f} mg is {:.1f} x its expected spread {:.2f} mg at {} in {} checks in a "
        "row: the calibration no longer fits the sensor",
        r.residual_mg, z, r.spread_mg, temp, high_windows_);
  } else if (z > options_.degraded_sigmas) {
    r.verdict = HealthVerdict::kDegraded;
    r.why = fmt::format("residual {:+.2f} mg is {:.1f} x its expected spread {:.2f} mg at {}",
                        r.residual_mg, z, r.spread_mg, temp);
  } else if (!(r.predicted_error_mg <= options_.max_predicted_error_mg)) {
    r.verdict = HealthVerdict::kDegraded;
    const auto& t = cal.temperature;
    const std::string seen =
        t && std::isfinite(t->min_seen_c)
            ? fmt::format(" (calibrated at {:.1f}..{:.1f} C)", t->min_seen_c, t->max_seen_c)
            : std::string();
    r.why = fmt::format("predicted error {:.2f} mg at {} exceeds {:.2f} mg{}", r.predicted_error_mg,
                        temp, options_.max_predicted_error_mg, seen);
  } else {
    r.verdict = HealthVerdict::kOk;
    r.why = fmt::format("residual {:+.2f} mg within {:.0f} x its expected spread {:.2f} mg at {}",
                        r.residual_mg, options_.degraded_sigmas, r.spread_mg, temp);
  }
  return r;
}

}  // namespace accelcal::calib
