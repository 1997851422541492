// The calibration solver: distinct orientations in, a Calibration out (a = M (p - b), M upper
// triangular, and the temperature terms a = D(T) M (p - b(T)) when the holds have
// temperatures), with its uncertainty, quality, gate verdict and the next pose to hold.
// The math is in docs/solver.md.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/orientation.hpp"
#include "calib/solver_options.hpp"

namespace accelcal::calib {

struct SolveResult {
  Calibration calibration;  // filled even when not accepted (for reports)
  bool accepted = false;    // passed the quality gate
  std::string reason;       // why not accepted; empty when accepted
  // Where to hold the sensor next: the unit vector (sensor frame) that should point up, i.e.
  // the direction of the corrected reading, and the predicted RMS error (mg, over all
  // directions) once a hold there is added. Zero vector if it could not be computed.
  // With SolverOptions::reachable_tilt_deg the direction is one the carrier can reach and the
  // prediction is over the reachable directions (calibration.reachable).
  Eigen::Vector3d next_best_direction = Eigen::Vector3d::Zero();
  double next_best_predicted_mg = 0.0;
  // Whether that hold would lower the predicted error by at least SolverOptions::min_useful_gain
  // of it: false means more poses (reachable ones, when tilt-limited) would not help.
  bool more_poses_help = true;
  // Why the temperature terms were not estimated although the holds have temperatures (e.g. a
  // plain least-squares model over too small a span); empty otherwise.
  std::string temperature_note;
};

// Solves for the calibration. Throws accelcal::Error only for invalid options (e.g.
// sigma_per_tolerance < 1, gravity <= 0); bad data gives accepted = false with a reason.
SolveResult solve(const std::vector<Orientation>& orientations, const SolverOptions& options = {});

}  // namespace accelcal::calib
