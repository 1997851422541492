// What the solver is asked to do: which model, which units, which priors, which gate.
// Defaults suit an MPU6050 read in g (the driver's output).
#pragma once

#include <Eigen/Core>

#include "accelcal/calibration.hpp"
#include "accelcal/gravity.hpp"

namespace accelcal::calib {

// Datasheet tolerances of the MPU6050 (product specification rev 3.4, accelerometer table),
// used as Gaussian priors by Model::kAuto. Each tolerance is at least one standard deviation:
// std = tolerance * sigma_per_tolerance with sigma_per_tolerance >= 1 (real chips exceed the
// typical figures, so the prior must stay wide).
struct Priors {
  double sensitivity_tolerance = 0.03;  // relative, per axis (diagonal of M / nominal)
  double cross_axis_tolerance = 0.02;   // relative, off-diagonal terms of M / nominal
  Eigen::Vector3d offset_tolerance_mg{50.0, 50.0, 80.0};  // zero-g offset, x y z
  // Temperature drift (the same table): zero-g level change +-35 mg (x, y) and +-60 mg (z) over
  // 0..70 C, i.e. +-0.5 / 0.86 mg per C, and sensitivity change +-0.02 % per C.
  Eigen::Vector3d offset_drift_tolerance_mg_per_c{0.5, 0.5, 0.86};
  double scale_drift_tolerance_per_c = 0.0002;
  double sigma_per_tolerance = 1.0;  // >= 1: one tolerance is this many standard deviations

  double sensitivity_std() const { return sensitivity_tolerance * sigma_per_tolerance; }
  double cross_axis_std() const { return cross_axis_tolerance * sigma_per_tolerance; }
  Eigen::Vector3d offset_std_mg() const { return offset_tolerance_mg * sigma_per_tolerance; }
  Eigen::Vector3d offset_drift_std_mg_per_c() const {
    return offset_drift_tolerance_mg_per_c * sigma_per_tolerance;
  }
  double scale_drift_std_per_c() const { return scale_drift_tolerance_per_c * sigma_per_tolerance; }
};

// Whether the solve estimates the temperature terms (docs/solver.md#temperature).
enum class TemperatureTerms {
  // When every usable orientation has a temperature: always for `auto` (the drift priors keep
  // them at 0 +- the datasheet until the data span temperatures), for `full` and `bias-scale`
  // (plain least squares) only when the temperatures span min_temperature_span_c and there are
  // enough orientations; never for `paper`.
  kAuto,
  kOff,  // temperature-blind: a = M (p - b)
};

struct SolverOptions {
  Model model = Model::kAuto;
  // `auto` only: with at least 9 distinct orientations, keep the cross-axis terms only when
  // leave-one-hold-out refits say the data support them (docs/solver.md#model-selection).
  // false: always the 9 terms (the behaviour before; for comparisons and the benchmark).
  bool select_model = true;
  double gravity_mps2 = kStandardGravity;  // or accelcal::wgs84_gravity(lat, height)
  InputUnits units = InputUnits::kG;
  // Nominal sensitivity for InputUnits::kCounts and kRaw (counts per g). 0 = infer it from the
  // data (sphere/ellipsoid fit); for kCounts 0 means the MPU6050's +-2 g figure, 16384.
  double counts_per_g = 0.0;
  Priors priors;
  TemperatureTerms temperature = TemperatureTerms::kAuto;
  double min_temperature_span_c = 5.0;  // for the models without priors

  // Robust loss (Huber) threshold and rejection limit, in standard deviations of a residual.
  double huber_sigmas = 3.0;
  double reject_sigmas = 6.0;
  // Residuals below this are never rejected, whatever their sigma (guards against a noise
  // estimate that is far too small, e.g. a quantised, perfectly still sensor).
  double reject_floor_mg = 2.0;

  // Quality gate.
  double max_residual_rms_mg = 20.0;
  double min_scale = 0.8;  // each diagonal of M relative to the nominal sensitivity
  double max_scale = 1.2;

  // Holds whose corrected directions lie within this angle count as one distinct orientation
  // for the gate (revisits, or holds passed one per segment, still each give a residual).
  double distinct_angle_deg = 10.0;

  // A carrier that tilts at most this far from resting level (a vehicle, a mounted box, a
  // telescope): guidance proposes only directions within it and the predicted error is stated
  // over them too (docs/solver.md#tilt-limited-carriers). 0: every direction is reachable.
  double reachable_tilt_deg = 0.0;
  // The carrier's resting up direction (corrected, sensor frame); zero: the first accepted
  // hold's (a session starts with the carrier at rest).
  Eigen::Vector3d reachable_up = Eigen::Vector3d::Zero();
  // More poses help while the best next one would lower the predicted error (over the reachable
  // directions when tilt-limited) by at least this fraction (SolveResult::more_poses_help).
  double min_useful_gain = 0.1;

  int max_iterations = 100;
  // Next-best orientation: candidate directions evaluated (a Fibonacci grid on the sphere).
  int next_best_candidates = 400;
  // Samples assumed for the next hold; 0 = the median of the orientations given.
  double next_best_samples = 0.0;
};

}  // namespace accelcal::calib
