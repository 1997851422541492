// A calibration with every field set, for round-trip and store tests.
#pragma once

#include <cmath>
#include <limits>

#include "accelcal/calibration.hpp"

namespace accelcal::io::testing {

inline Calibration full_calibration(double scale = 1.0) {
  Calibration c;
  c.model = Model::kAuto;
  c.input_units = InputUnits::kRaw;
  c.gravity_mps2 = 9.81744;
  c.matrix << 0.00241278 * scale, -8.1e-6, -2.1e-5, 0, 0.00242712, -5.2e-5, 0, 0, 0.00241168;
  c.bias = Eigen::Vector3d(33124.2, 33275.2, 32364.4);
  c.parameter_names = {"m00", "m01", "m02", "m11", "m12", "m22", "b0", "b1", "b2"};
  c.parameter_std = Eigen::VectorXd::LinSpaced(9, 1e-6, 9e-6);
  c.covariance = Eigen::MatrixXd::Identity(9, 9) * 1e-12;
  c.covariance(0, 1) = c.covariance(1, 0) = 3e-13;
  c.prior_dominated = {"m01", "m02"};
  c.quality.converged = true;
  c.quality.iterations = 7;
  c.quality.residual_rms_mg = 0.41;
  c.quality.residual_max_mg = 1.2;
  c.quality.predicted_rms_error_mg = 0.33;
  c.quality.condition_number = 1234.5;
  c.quality.orientations = 2;
  OrientationRecord a;
  a.mean = Eigen::Vector3d(33120.5, 33270.25, 36427.0);
  a.variance = Eigen::Vector3d(12.5, 13.0, 14.25);
  a.samples = 5000;
  a.segments = 2;
  a.temp_c = 26.5;
  a.residual_mg = 0.25;
  OrientationRecord b = a;
  b.mean.z() = 28300.0;
  b.temp_c = std::numeric_limits<double>::quiet_NaN();
  b.rejected = true;
  b.reject_reason = "residual 31 mg is 9.1 sigma";
  c.orientations = {a, b};
  c.created_utc = "2026-12-12T09:30:00Z";
  c.sensor.kind = "mpu6050";
  c.sensor.bus = "/dev/i2c-1";
  c.sensor.address = 0x68;
  c.sensor.who_am_i = 0x68;
  c.sensor.range_g = 2;
  c.sensor.source = "bench";
  ModelSelection m;
  m.kept = Model::kFull;
  m.reason =
      "cross-axis terms kept: leave-one-hold-out RMS of |a|-g 1.07 mg with them, 1.31 without";
  m.folds = 40;
  m.loo_rms_mg_6 = 1.31;
  m.loo_rms_mg_9 = 1.07;
  c.model_selection = m;
  ReachableDirections r;
  r.tilt_deg = 15.0;
  r.up = Eigen::Vector3d(0.6, 0.0, 0.8);
  r.predicted_rms_error_mg = 0.52;
  c.reachable = r;
  return c;
}

}  // namespace accelcal::io::testing
