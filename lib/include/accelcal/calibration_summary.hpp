// The few figures that tell stored calibrations apart in a list (accelctl history, the report's
// "Stored calibrations" section, the daemon's HISTORY reply): when, how good, how many
// orientations, at what temperature.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>

#include "accelcal/calibration.hpp"

namespace accelcal {

struct CalibrationSummary {
  std::string created_utc;  // empty when the file has none
  double predicted_rms_error_mg = std::numeric_limits<double>::infinity();  // +inf: unbounded
  double residual_rms_mg = std::numeric_limits<double>::infinity();         // +inf: unknown
  std::size_t orientations = 0;
  // Mean temperature of the accepted holds, weighted by their samples; none without any.
  std::optional<double> temp_c;
};

CalibrationSummary summarize(const Calibration& cal);

}  // namespace accelcal
