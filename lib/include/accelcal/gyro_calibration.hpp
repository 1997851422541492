// A gyroscope calibration: the correction w = M (r - b) that turns a rate reading r (input
// units) into angular rate in rad/s, expressed in the accelerometer's calibrated frame (so the
// misalignment between the two triads is part of M), plus what is needed to trust it. Solved by
// calib::solve_gyro (lib/calib/gyro_calibration.hpp); stored as the `gyro` object of the
// calibration file (lib/io/gyro_calibration_json.hpp, docs/calibration-format.md).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace accelcal {

// The units of the rate readings a gyro calibration applies to.
enum class GyroUnits {
  kRadPerS,  // nominal rad/s
  kDegPerS,  // nominal deg/s
  kCounts,   // signed two's-complement counts (MPU6050: 131 per deg/s at +-250 deg/s)
  kRaw,      // any linear unit with an unknown scale and offset (e.g. offset-binary counts)
};

const char* to_string(GyroUnits u);
// Accepts "rad/s", "deg/s", "counts", "raw"; nullopt otherwise.
std::optional<GyroUnits> gyro_units_from_string(const std::string& s);

// One still hold as the gyro saw it: its mean rate (the zero-rate reading then) and noise.
struct GyroHoldRecord {
  double start_t_s = 0.0;
  double end_t_s = 0.0;
  std::size_t samples = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();      // input units
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  // per-sample, input units^2
  double temp_c = 0.0;                                 // NaN when not measured
};

// The motion between two consecutive holds: how far the corrected rate, integrated, carries the
// first hold's gravity direction from the second's.
struct GyroPairRecord {
  std::size_t from_hold = 0;  // index into GyroCalibration::holds
  std::size_t to_hold = 0;
  double rotation_deg = 0.0;      // angle between the two measured gravity directions
  double residual_deg = 0.0;      // angle between predicted and measured, calibrated
  double uncalibrated_deg = 0.0;  // the same with the nominal correction (prior mean)
  bool rejected = false;
  std::string reject_reason;  // empty unless rejected
};

struct GyroQuality {
  bool converged = false;
  int iterations = 0;
  double residual_rms_deg = 0.0;  // over accepted pairs
  double residual_max_deg = 0.0;
  double uncalibrated_rms_deg = 0.0;  // the nominal correction on the same pairs
  double bias_std_dps = 0.0;          // largest per-axis standard deviation of b, deg/s
  double bias_spread_dps = 0.0;       // largest per-axis std of the holds' zero-rate readings
  double condition_number = 0.0;      // of the weighted information matrix of M
  std::size_t pairs = 0;              // accepted
};

struct GyroCalibration {
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();  // M: input units -> rad/s
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();        // b: zero-rate reading, input units
  GyroUnits input_units = GyroUnits::kRadPerS;

  // Parameters m00 m01 ... m22 b0 b1 b2 (input units), their std and covariance (12 x 12).
  std::vector<std::string> parameter_names;
  Eigen::VectorXd parameter_std;
  Eigen::MatrixXd covariance;
  std::vector<std::string> prior_dominated;

  GyroQuality quality;
  std::vector<GyroHoldRecord> holds;
  std::vector<GyroPairRecord> pairs;

  // w [rad/s] = M (r - b)
  Eigen::Vector3d apply(const Eigen::Vector3d& r) const { return matrix * (r - bias); }
};

}  // namespace accelcal
