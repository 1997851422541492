// The gyroscope solver: rate bias from every still hold, scale and misalignment from the motion
// between consecutive holds (IMU-TK's idea: the corrected rate, integrated over a turn, must
// carry the first hold's gravity direction onto the second's). Model w = M (r - b) in rad/s,
// M a general 3x3 in the accelerometer's calibrated frame. docs/solver.md#gyroscope.
//
//   std::vector<calib::GyroHold> holds = ...;   // sample ranges + calibrated gravity directions
//   calib::GyroSolverOptions o;  o.units = GyroUnits::kCounts;
//   calib::GyroSolveResult r = calib::solve_gyro(t, rates, holds, o);
//   if (r.accepted) use(r.calibration);          // w = r.calibration.apply(raw)
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <span>
#include <string>

#include "accelcal/calibration.hpp"
#include "accelcal/gyro_calibration.hpp"
#include "accelcal/sample.hpp"
#include "accelcal/segment.hpp"

namespace accelcal::calib {

// One still hold: where it sits in the rate stream and which way gravity pointed.
struct GyroHold {
  std::size_t first = 0;  // first sample index in the rate stream
  std::size_t last = 0;   // last sample index, inclusive
  // Unit gravity ("up", the direction of the corrected accelerometer mean) in the
  // accelerometer's calibrated frame, and its standard deviation per tangent axis (radians).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double up_std_rad = 1e-4;
  double temp_c = std::numeric_limits<double>::quiet_NaN();
  // Samples the sensor reported lost (a FIFO overflow) in the motion that ends at this hold:
  // that turn is rejected even where its time stamps show no gap (one lost sample is only two
  // periods apart).
  std::size_t lost_before = 0;
};

struct GyroSolverOptions {
  GyroUnits units = GyroUnits::kRadPerS;
  int range_dps = 250;  // for kCounts: 131 counts per deg/s at 250, 65.5 at 500, ...
  // MPU6050 datasheet (gyroscope section) as Gaussian priors, tolerance = sigma_per_tolerance
  // standard deviations: sensitivity +-3 %, cross-axis +-2 %, zero-rate offset +-20 deg/s. The
  // scale and offset priors need known units (none for kRaw); the cross-axis one is relative.
  bool priors = true;
  double sensitivity_tolerance = 0.03;
  double cross_axis_tolerance = 0.02;
  double zero_rate_tolerance_dps = 20.0;
  double sigma_per_tolerance = 1.0;
  // A pair whose motion has a time gap over this many median sample periods lost samples (a
  // FIFO overflow, a dropped line): it cannot be integrated and is rejected.
  double max_gap_periods = 3.0;
  // After the fit, the worst pair is rejected while its residual exceeds reject_sigmas robust
  // standard deviations of all residuals and reject_floor_deg; up to a quarter of the pairs.
  double reject_sigmas = 6.0;
  double reject_floor_deg = 1.0;
  // Quality gate.
  std::size_t min_pairs = 3;  // 6 without priors (kRaw): 2 equations each, 9 unknowns
  double max_residual_rms_deg = 3.0;
  double min_scale = 0.8, max_scale = 1.2;  // diagonal of M relative to the nominal
  int max_iterations = 50;
};

struct GyroSolveResult {
  GyroCalibration calibration;
  bool accepted = false;
  std::string reason;          // the first failed check, empty when accepted
  double nominal_scale = 0.0;  // rad/s per input unit assumed (or found, kRaw) before the fit
};

// Nominal rad/s per unit for known units (kRaw: 0, unknown).
double nominal_gyro_scale(GyroUnits units, int range_dps);

// Holds in time order; consecutive holds form the pairs. `t_s` and `rates` are the whole rate
// stream (same length, time increasing). Throws accelcal::Error for invalid options or hold
// ranges outside the stream; bad data gives accepted = false and a reason.
GyroSolveResult solve_gyro(std::span<const double> t_s, std::span<const Eigen::Vector3d> rates,
                           std::span<const GyroHold> holds, const GyroSolverOptions& options = {});

// The hold over accelerometer samples [first, last] (the same indices as the rate stream's):
// its gravity direction from the mean corrected with `acc_cal`, that direction's noise from the
// samples' variance, its mean temperature. Throws accelcal::Error for a range outside `acc`.
GyroHold make_gyro_hold(std::span<const Sample> acc, std::size_t first, std::size_t last,
                        const Calibration& acc_cal);
// The same from a still segment's moments, for a caller that did not keep the samples (the
// daemon's session): samples [first_index, first_index + count - 1] of its stream.
GyroHold make_gyro_hold(const Segment& segment, const Calibration& acc_cal);

// The angle (degrees) between hold `to`'s gravity direction and hold `from`'s carried by the
// rates integrated with `cal` over the motion between them.
double gyro_pair_residual_deg(std::span<const double> t_s, std::span<const Eigen::Vector3d> rates,
                              const GyroHold& from, const GyroHold& to, const Eigen::Matrix3d& m,
                              const Eigen::Vector3d& bias);

}  // namespace accelcal::calib
