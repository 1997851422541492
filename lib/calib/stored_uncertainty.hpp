// The solver's uncertainty rebuilt from a stored calibration (its M, b and the parameter
// covariance in output units), for whoever holds only the file: the predicted error in one
// direction, over the sphere, each hold's residual and noise, and the next-best pose. The same
// functions as the solver (model_params.hpp, hold_statistics.hpp, next_best.hpp), fed with the
// internal parameters recovered from the file.
//
// Recovery: the internal parameterisation a/g = N (q - beta), q = kappa (p - c) is fixed only
// up to the choice of kappa and c; every figure here is invariant under that choice (the
// covariance transforms with it), so kappa = mean(diag M) / g and c = b (beta = 0) are used;
// the drift terms are gamma = kappa bias_per_c and k = scale_per_c, each hold at its own
// temperature. The figures in one direction and over the sphere are at the reference
// temperature (Calibration::predicted_rms_error_mg(T) has the rest).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "accelcal/calibration.hpp"
#include "calib/model_params.hpp"
#include "calib/next_best.hpp"

namespace accelcal::calib {

struct StoredUncertainty {
  ParamVector theta;
  InputFrame frame;
  std::vector<int> free;       // indices into theta of the stored parameters, in file order
  Eigen::MatrixXd covariance;  // of theta[free], internal units
  std::optional<TemperatureModel> temperature;  // T0 for the holds' dt
};

// nullopt when the calibration has no covariance (unbounded), or names a parameter the solver
// does not know.
std::optional<StoredUncertainty> stored_uncertainty(const Calibration& cal);

// Predicted RMS length of the error of the corrected acceleration (mg) when the specific force
// points along the unit vector `up` (sensor frame): sqrt(trace(A(u) C A(u)^T)).
double predicted_error_mg(const StoredUncertainty& s, const Eigen::Vector3d& up);
// Its part across `up`: what a tilt reading taken at rest along `up` is made of (1 mg of it is
// 0.0573 deg of tilt). A tilt-limited carrier determines this part even where the error over
// all directions rests on the priors (docs/solver.md#tilt-limited-carriers).
double predicted_tilt_error_mg(const StoredUncertainty& s, const Eigen::Vector3d& up);
// Over all directions: quality.predicted_rms_error_mg.
double predicted_rms_error_mg(const StoredUncertainty& s);

// A stored orientation as the solver weighed it: |a| - g after correction (mg), the standard
// deviation of that figure from the hold's own noise (mg), and the corrected direction.
struct HoldFit {
  double residual_mg = 0.0;
  double noise_mg = 0.0;
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
};
HoldFit hold_fit(const Calibration& cal, const OrientationRecord& o);

// Where to hold next, with the noise of the median hold (and the solver's excess-scatter factor
// recomputed from the stored residuals), as the solver's own next-best search: for a
// tilt-limited carrier (`reachable`) among the directions it can reach, with the figures over
// them.
NextBestPose stored_next_best(const Calibration& cal, const StoredUncertainty& s,
                              int candidates = 400);

}  // namespace accelcal::calib
