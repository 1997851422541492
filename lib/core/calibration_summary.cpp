#include "accelcal/calibration_summary.hpp"

#include <cmath>

namespace accelcal {

CalibrationSummary summarize(const Calibration& cal) {
  CalibrationSummary s;
  s.created_utc = cal.created_utc;
  s.predicted_rms_error_mg = cal.quality.predicted_rms_error_mg;
  s.residual_rms_mg = cal.quality.residual_rms_mg;
  s.orientations = cal.quality.orientations;
  double weighted = 0.0, samples = 0.0;
  for (const OrientationRecord& o : cal.orientations) {
    if (!o.rejected && std::isfinite(o.temp_c)) {
      weighted += o.temp_c * static_cast<double>(o.samples);
      samples += static_cast<double>(o.samples);
    }
  }
  if (samples > 0.0)
    s.temp_c = weighted / samples;
  return s;
}

}  // namespace accelcal
