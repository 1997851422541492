// In-service refinement (issue 12 item 4): outside sessions the health check's still windows
// become holds when they add what the kept holds lack -- a direction, or a direction already
// kept but at a temperature not yet seen (temperature buckets, as AOSP's runtime accelerometer
// calibration keeps them) -- and the daemon re-solves from the kept holds in the background. A
// new calibration replaces the stored one only when it passes the quality gate and predicts a
// clearly lower error at the temperature the sensor is at now, and no higher one at the
// temperature the stored one was made at. docs/detector.md#in-service-refinement.
#pragma once

#include <span>
#include <string>

#include "accelcal/calibration.hpp"
#include "accelcal/orientation.hpp"
#include "calib/solver.hpp"

namespace accelcal::calib {

struct RefineOptions {
  double distinct_angle_deg = 10.0;  // a direction this close to a kept one is not new ...
  double temp_bucket_c = 5.0;        // ... unless it lies in another temperature bucket
  // The candidate must predict below (1 - min_improvement) x the stored one's error now, and
  // at most (1 + min_improvement) x it at the stored one's reference temperature.
  double min_improvement = 0.1;
  // The configured gate on the prediction at the candidate's reference temperature (as a
  // session's result must pass it).
  double max_predicted_error_mg = 10.0;
};

// The bucket of a temperature: floor(temp_c / temp_bucket_c); buckets are fixed in C (0-5,
// 5-10, ...), so a sensor wandering across a boundary fills two, not one per wobble.
long temperature_bucket(double temp_c, double temp_bucket_c);

// Whether `hold` adds coverage: no kept hold within distinct_angle_deg lies in its temperature
// bucket. A hold or kept hold without a temperature counts as in every bucket.
bool adds_coverage(const Orientation& hold, std::span<const Orientation> kept,
                   const RefineOptions& options);

struct RefineVerdict {
  bool replace = false;
  std::string why;            // either way, for the log
  double current_mg = 0.0;    // the stored calibration's prediction at temp_c
  double candidate_mg = 0.0;  // the candidate's
};

// `candidate` a solve of the kept holds, `current` the stored calibration, `temp_c` the
// temperature of the window that triggered the solve (NaN: the reference temperatures).
RefineVerdict judge_refinement(const SolveResult& candidate, const Calibration& current,
                               double temp_c, const RefineOptions& options);

}  // namespace accelcal::calib
