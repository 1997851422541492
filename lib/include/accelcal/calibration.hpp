// A calibration: the correction a = M (p - b) that turns a reading p (input units) into
// acceleration in m/s^2, plus everything needed to trust it (uncertainty, quality, the poses it
// came from, the sensor it belongs to). The file format is lib/io/calibration_file.hpp and
// docs/calibration-format.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/alignment.hpp"

namespace accelcal {

// Which parameters the solver estimates; see docs/architecture.md#models.
enum class Model {
  kPaper,      // M = g diag(k), b = 0: the seed paper's scale-only model (3 parameters)
  kBiasScale,  // diagonal M and b (6): the classic six-position method
  kFull,       // upper-triangular M and b (9), as IMU-TK
  kAuto,       // kFull with datasheet-tolerance Gaussian priors (MAP): usable from 3 poses
};

const char* to_string(Model m);
// Accepts "paper", "bias-scale", "full", "auto"; nullopt otherwise.
std::optional<Model> model_from_string(const std::string& s);

// The units of the readings the calibration applies to.
enum class InputUnits {
  kG,       // nominal g (driver output: counts / sensitivity)
  kMps2,    // nominal m/s^2
  kCounts,  // signed two's-complement counts (MPU6050 registers)
  kRaw,     // any linear unit with an unknown offset (e.g. offset-binary counts)
};

const char* to_string(InputUnits u);
// Accepts "g", "mps2", "counts", "raw"; nullopt otherwise.
std::optional<InputUnits> input_units_from_string(const std::string& s);

// One distinct orientation the calibration used: the sample-weighted mean of its segments.
struct OrientationRecord {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();      // input units
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  // per-sample noise variance, units^2
  std::size_t samples = 0;
  std::size_t segments = 0;
  double temp_c = 0.0;       // NaN when not measured
  double residual_mg = 0.0;  // |a| - g after correction, in mg (1 mg = g/1000 of local gravity)
  bool rejected = false;
  std::string reject_reason;  // empty unless rejected
};

struct CalibrationQuality {
  bool converged = false;
  int iterations = 0;
  double residual_rms_mg = 0.0;  // over accepted orientations
  double residual_max_mg = 0.0;
  double predicted_rms_error_mg = 0.0;  // predicted RMS error of corrected acc over all directions
  double condition_number = 0.0;        // of the (weighted) Jacobian / information matrix
  std::size_t orientations = 0;         // distinct orientations accepted
};

// Where the calibration came from; every field optional except `kind`.
struct SensorIdentity {
  std::string kind;  // "mpu6050", "sim", "file"
  std::string bus;   // "/dev/i2c-1"
  int address = -1;  // 7-bit I2C address, -1 unknown
  int who_am_i = -1;
  int range_g = 0;     // full-scale range, 0 unknown
  std::string source;  // e.g. input file name
};

// How the correction changes with the sensor's temperature T (docs/calibration-format.md):
//   a = D(T) M (p - b(T)),  b(T) = b + c (T - T0),  D(T) = diag(1 + k (T - T0))
// c is the zero-g offset's drift (input units per C), k the relative drift of each corrected
// axis' scale (per C), T0 the reference temperature (where M and b hold as they are).
struct TemperatureModel {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

  double reference_c = 25.0;                              // T0
  Eigen::Vector3d bias_per_c = Eigen::Vector3d::Zero();   // c
  Eigen::Vector3d scale_per_c = Eigen::Vector3d::Zero();  // k
  // The temperatures of the accepted orientations the terms rest on (NaN: none, e.g. a truth).
  double min_seen_c = kUnknown;
  double max_seen_c = kUnknown;
  // Predicted mean squared error of the corrected acceleration at T, in mg^2, as the quadratic
  // e0 + e1 (T - T0) + e2 (T - T0)^2 (from the covariance; NaN when not predicted).
  std::array<double, 3> predicted_mse_mg2{kUnknown, kUnknown, kUnknown};

  double delta(double temp_c) const { return temp_c - reference_c; }
};

// How `auto` chose its static terms (docs/solver.md#model-selection): the 6-term form (per-axis
// scale and offset, like bias-scale) or the 9-term form (with the cross-axis terms, like full),
// both with the datasheet priors. Present only for calibrations solved with model `auto`.
struct ModelSelection {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

  Model kept = Model::kFull;  // kBiasScale (6 terms) or kFull (9 terms)
  std::string reason;         // in words, with the figures
  std::size_t folds = 0;      // holds left out in turn (0: too few distinct orientations)
  // Leave-one-hold-out RMS of |a| - g (mg) of each form; NaN when the folds did not run.
  double loo_rms_mg_6 = kUnknown;
  double loo_rms_mg_9 = kUnknown;
};

// A tilt-limited carrier (SolverOptions::reachable_tilt_deg): the directions it can point up and
// the predicted error over them (quality.predicted_rms_error_mg stays over all directions).
struct ReachableDirections {
  double tilt_deg = 180.0;                        // up within this angle of `up`
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // resting up, unit, sensor frame
  double predicted_rms_error_mg = std::numeric_limits<double>::quiet_NaN();
  // The error over them that the prediction says is exceeded with probability 10 %
  // (calib/error_bound.hpp): over a cap one or two unseen combinations carry most of the error,
  // so one calibration's error does not concentrate at the RMS.
  double predicted_bound_mg = std::numeric_limits<double>::quiet_NaN();
};

struct Calibration {
  // Version 2 adds `temperature`, version 3 `alignment` (the carrier's frame; temperature
  // optional). A file is written with the lowest version that holds what it has, so readers
  // that predate a term keep reading calibrations that have none, and refuse (by the version)
  // those whose correction they could not apply.
  static constexpr int kFormatVersion = 3;
  static constexpr int kFormatVersionWithTemperature = 2;
  static constexpr int kFormatVersionWithoutTemperature = 1;

  Model model = Model::kAuto;
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();  // M: input units -> m/s^2
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();        // b: input units
  InputUnits input_units = InputUnits::kG;
  double gravity_mps2 = 9.80665;

  // Estimated parameters in solver order (e.g. "m00","m01",...,"b0"), their standard
  // deviations and full covariance; `prior_dominated` lists those the data did not determine.
  std::vector<std::string> parameter_names;
  Eigen::VectorXd parameter_std;
  Eigen::MatrixXd covariance;
  std::vector<std::string> prior_dominated;

  CalibrationQuality quality;
  std::vector<OrientationRecord> orientations;
  std::string created_utc;  // ISO 8601, e.g. 2026-12-12T09:30:00Z
  SensorIdentity sensor;
  std::optional<TemperatureModel> temperature;  // absent: the correction ignores temperature
  // The carrier's frame (`accelctl level`): a = R M (p - b). Absent: the chip's frame.
  std::optional<CarrierAlignment> alignment;
  std::optional<ModelSelection> model_selection;  // absent: the model was forced (not auto)
  std::optional<ReachableDirections> reachable;   // absent: every direction reachable

  // a [m/s^2] = R M (p - b): at the reference temperature when there are temperature terms;
  // R is the identity without an alignment.
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return aligned(matrix * (p - bias)); }
  // a = R M(T) (p - b(T)); a non-finite temp_c means the reference temperature.
  Eigen::Vector3d apply(const Eigen::Vector3d& p, double temp_c) const {
    return aligned(matrix_at(temp_c) * (p - bias_at(temp_c)));
  }
  // A corrected acceleration in the chip's frame turned into the carrier's (R a).
  Eigen::Vector3d aligned(const Eigen::Vector3d& a_chip) const {
    return alignment ? Eigen::Vector3d(alignment->rotation * a_chip) : a_chip;
  }
  // M(T) = D(T) M and b(T) = b + c (T - T0); M and b without temperature terms (the chip's
  // frame: no alignment).
  Eigen::Matrix3d matrix_at(double temp_c) const;
  Eigen::Vector3d bias_at(double temp_c) const;
  // The predicted RMS error at temp_c (mg): quality.predicted_rms_error_mg without temperature
  // terms or for a non-finite temp_c, else from temperature->predicted_mse_mg2.
  double predicted_rms_error_mg(double temp_c) const;
  // The same over the directions the carrier can reach: for a tilt-limited carrier
  // (`reachable`) its figure plus the growth of predicted_rms_error_mg away from the reference
  // temperature (stated over all directions: an upper bound for the cap's), else
  // predicted_rms_error_mg(temp_c). What a gate on the predicted error compares: a carrier that
  // never points the other directions up is not judged by the priors' error there.
  double predicted_rms_error_reachable_mg(double temp_c) const;

  // The identity correction for readings in g or m/s^2 (an "uncalibrated" placeholder).
  static Calibration nominal(InputUnits units, double gravity_mps2 = 9.80665);
};

}  // namespace accelcal
