// In-service health (issue 12 item 4): outside calibration sessions the daemon keeps the static
// detector running on the stream; over every `window_s` of still samples it compares |a| of
// the corrected mean reading with g. The residual's expected spread is the mean's noise plus
// the calibration's predicted error at the window's temperature (projected on one direction:
// predicted / sqrt(3)), so a verdict follows the calibration's own honesty: a calibration used
// far from the temperatures it saw predicts more and tolerates more. docs/detector.md#health.
//
//   ok           |residual| <= degraded_sigmas x spread, and the predicted error at this
//                temperature is within max_predicted_error_mg
//   degraded     beyond degraded_sigmas, or the prediction at this temperature is too large
//   recalibrate  beyond recalibrate_sigmas in recalibrate_windows windows in a row (a drift
//                that one window of noise does not explain), or no calibration in use
//
// O(1) per sample, no allocation on the sample path except when a window completes.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>

#include "accelcal/calibration.hpp"
#include "accelcal/orientation.hpp"
#include "accelcal/sample.hpp"
#include "calib/static_detector.hpp"

namespace accelcal::calib {

enum class HealthVerdict { kOk, kDegraded, kRecalibrate };
const char* to_string(HealthVerdict v);

struct HealthOptions {
  double window_s = 10.0;  // still time averaged into one check
  double degraded_sigmas = 3.0;
  double recalibrate_sigmas = 6.0;
  int recalibrate_windows = 3;
  double max_predicted_error_mg = 10.0;  // beyond it at this temperature: degraded
};

struct HealthReport {
  HealthVerdict verdict = HealthVerdict::kOk;
  std::string why;
  double residual_mg = 0.0;         // |a| - g of the window's mean, mg of local gravity
  double spread_mg = 0.0;           // expected 1-sigma spread of the residual
  double temp_c = 0.0;              // NaN when the sensor gives none
  double predicted_error_mg = 0.0;  // the calibration's prediction at temp_c (over directions)
  std::size_t samples = 0;          // in the window
  double t_s = 0.0;                 // sample time at the window's end
  Eigen::Vector3d up = Eigen::Vector3d::Zero();  // the corrected direction of gravity, unit
  // With rates pushed (the gyro, corrected, rad/s): their mean over the window, the zero-rate
  // offset left after the gyro's calibration (its drift while still); NaN without.
  Eigen::Vector3d rate_mean = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // The window as a hold (raw mean and per-sample variance in nominal g, samples, temperature,
  // times): in-service refinement keeps it when it adds a direction or a temperature.
  Orientation hold;
};

class HealthMonitor {
 public:
  // Readings in nominal g. Throws accelcal::Error for a non-positive window or factor.
  explicit HealthMonitor(HealthOptions options = {}, DetectorOptions detector = {});

  // The calibration in use (nullopt: none; every check then says recalibrate). Starts a new
  // window and forgets the run of high residuals.
  void set_calibration(std::optional<Calibration> calibration);
  // One reading (and the gyro's corrected rate beside it, when read); a report when it
  // completed a window of still samples.
  std::optional<HealthReport> push(const Sample& sample, const Eigen::Vector3d* rate = nullptr);
  // Forgets the open window (e.g. a calibration session used the stream meanwhile).
  void restart_window();

  const HealthOptions& options() const { return options_; }

 private:
  HealthReport evaluate();

  HealthOptions options_;
  StaticDetector detector_;
  std::optional<Calibration> calibration_;
  // The open window, accumulated relative to its first reading (no lost digits).
  std::size_t n_ = 0;
  Eigen::Vector3d ref_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_sq_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_sum_ = Eigen::Vector3d::Zero();
  std::size_t rate_n_ = 0;
  double temp_sum_ = 0.0;
  std::size_t temp_n_ = 0;
  double start_t_s_ = 0.0;
  double last_t_s_ = 0.0;
  int high_windows_ = 0;  // consecutive windows beyond recalibrate_sigmas
};

}  // namespace accelcal::calib
