#include <gtest/gtest.h>

#include <cmath>

#include "accelcal/error.hpp"
#include "accelcal/gravity.hpp"

namespace accelcal {
namespace {

// Reference values of WGS-84 normal gravity on the ellipsoid (NIMA TR8350.2 table 4.1:
// equator 9.7803253359, pole 9.8321849378 m/s^2).
TEST(Wgs84Gravity, MatchesTheDefiningValuesAtEquatorAndPole) {
  EXPECT_NEAR(wgs84_gravity(0.0, 0.0), 9.7803253359, 1e-9);
  EXPECT_NEAR(wgs84_gravity(90.0, 0.0), 9.8321849378, 1e-8);
  EXPECT_NEAR(wgs84_gravity(-90.0, 0.0), 9.8321849378, 1e-8);
}

TEST(Wgs84Gravity, FreeAirGradientIsAbout3point086MicroGalPerMetre) {
  const double g0 = wgs84_gravity(45.0, 0.0);
  const double g1000 = wgs84_gravity(45.0, 1000.0);
  EXPECT_NEAR((g0 - g1000) / 1000.0, 3.086e-6, 0.01e-6);
}

TEST(Wgs84Gravity, RejectsLatitudeOutOfRangeNamingTheField) {
  try {
    wgs84_gravity(91.0, 0.0);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "latitude");
  }
  EXPECT_THROW(wgs84_gravity(std::nan(""), 0.0), Error);
  EXPECT_THROW(wgs84_gravity(10.0, 1e7), Error);
}

}  // namespace
}  // namespace accelcal
