#include <gtest/gtest.h>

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
