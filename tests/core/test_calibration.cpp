#include <gtest/gtest.h>

#include <cmath>

#include "accelcal/calibration.hpp"

namespace accelcal {
namespace {

TEST(Calibration, AppliesMatrixAfterRemovingBias) {
  Calibration c;
  c.matrix << 2, 0.1, 0, 0, 3, 0, 0, 0, 4;
  c.bias = Eigen::Vector3d(1, 2, 3);
  const Eigen::Vector3d a = c.apply(Eigen::Vector3d(2, 3, 5));
  EXPECT_DOUBLE_EQ(a.x(), 2 * 1 + 0.1 * 1);
  EXPECT_DOUBLE_EQ(a.y(), 3 * 1);
  EXPECT_DOUBLE_EQ(a.z(), 4 * 2);
}

TEST(Calibration, NominalForReadingsInGScalesByGravity) {
  const Calibration c = Calibration::nominal(InputUnits::kG, 9.81);
  EXPECT_DOUBLE_EQ(c.apply(Eigen::Vector3d(0, 0, 1)).z(), 9.81);
  const Calibration m = Calibration::nominal(InputUnits::kMps2);
  EXPECT_DOUBLE_EQ(m.apply(Eigen::Vector3d(0, 0, 9.7)).z(), 9.7);
}

// A tilt-limited carrier's calibration is judged over the directions it can reach, and the
// temperature's growth of the error (stated over all directions) is added to that figure.
TEST(Calibration, ThePredictedErrorOverTheReachableDirectionsGrowsWithTemperature) {
  Calibration c;
  c.quality.predicted_rms_error_mg = 40.0;
  EXPECT_DOUBLE_EQ(c.predicted_rms_error_reachable_mg(NAN), 40.0);  // every direction reachable
  c.reachable = ReachableDirections{15.0, Eigen::Vector3d::UnitZ(), 3.0};
  EXPECT_DOUBLE_EQ(c.predicted_rms_error_reachable_mg(NAN), 3.0);
  EXPECT_DOUBLE_EQ(c.predicted_rms_error_reachable_mg(30.0), 3.0);  // no temperature terms
  TemperatureModel t;
  t.reference_c = 25.0;
  t.predicted_mse_mg2 = {1600.0, 0.0, 1.0};  // 40^2 at the reference, + 1 mg^2 per C^2
  c.temperature = t;
  EXPECT_DOUBLE_EQ(c.predicted_rms_error_reachable_mg(25.0), 3.0);
  // sqrt(9 + 16), the 16 the difference of 1616 and 1600: a few ULPs of those (aarch64 fuses the
  // multiply-adds, 24 ULPs of 5 off), not of 5.
  EXPECT_NEAR(c.predicted_rms_error_reachable_mg(29.0), 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.predicted_rms_error_mg(29.0), std::sqrt(1616.0));
  c.reachable->predicted_rms_error_mg = NAN;  // not stated: the figure over all directions
  EXPECT_DOUBLE_EQ(c.predicted_rms_error_reachable_mg(29.0), std::sqrt(1616.0));
}

TEST(Calibration, ModelAndUnitNamesRoundTrip) {
  for (Model m : {Model::kPaper, Model::kBiasScale, Model::kFull, Model::kAuto}) {
    EXPECT_EQ(model_from_string(to_string(m)), m);
  }
  for (InputUnits u : {InputUnits::kG, InputUnits::kMps2, InputUnits::kCounts, InputUnits::kRaw}) {
    EXPECT_EQ(input_units_from_string(to_string(u)), u);
  }
  EXPECT_FALSE(model_from_string("Full").has_value());
  EXPECT_FALSE(input_units_from_string("").has_value());
}

}  // namespace
}  // namespace accelcal
