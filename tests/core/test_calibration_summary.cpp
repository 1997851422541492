#include "accelcal/calibration_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace accelcal {
namespace {

OrientationRecord hold(std::size_t samples, double temp_c, bool rejected = false) {
  OrientationRecord o;
  o.samples = samples;
  o.temp_c = temp_c;
  o.rejected = rejected;
  return o;
}

TEST(CalibrationSummary, MeanTemperatureIsWeightedBySamplesOverAcceptedHoldsOnly) {
  Calibration cal;
  cal.created_utc = "2026-12-21T10:00:00Z";
  cal.quality.predicted_rms_error_mg = 0.7;
  cal.quality.residual_rms_mg = 0.4;
  cal.quality.orientations = 2;
  cal.orientations = {hold(300, 20.0), hold(100, 40.0), hold(1000, 90.0, /*rejected=*/true),
                      hold(500, std::nan(""))};
  const CalibrationSummary s = summarize(cal);
  EXPECT_EQ(s.created_utc, cal.created_utc);
  EXPECT_DOUBLE_EQ(s.predicted_rms_error_mg, 0.7);
  EXPECT_DOUBLE_EQ(s.residual_rms_mg, 0.4);
  EXPECT_EQ(s.orientations, 2u);
  ASSERT_TRUE(s.temp_c.has_value());
  EXPECT_DOUBLE_EQ(*s.temp_c, (300 * 20.0 + 100 * 40.0) / 400.0);  // 25 C
}

TEST(CalibrationSummary, NoTemperatureWithoutMeasuredHolds) {
  Calibration cal;
  cal.orientations = {hold(300, std::nan("")), hold(100, 30.0, /*rejected=*/true)};
  EXPECT_FALSE(summarize(cal).temp_c.has_value());
}

}  // namespace
}  // namespace accelcal
