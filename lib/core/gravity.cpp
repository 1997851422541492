#include "accelcal/gravity.hpp"

#include <cmath>
#include <string>

#include "accelcal/error.hpp"

namespace accelcal {

double wgs84_gravity(double latitude_deg, double height_m) {
  if (!std::isfinite(latitude_deg) || latitude_deg < -90.0 || latitude_deg > 90.0) {
    throw Error("latitude",
                "must be a number of degrees in [-90, 90], got " + std::to_string(latitude_deg));
  }
  if (!std::isfinite(height_m) || height_m < -12000.0 || height_m > 100000.0) {
    throw Error("height", "must be metres in [-12000, 100000], got " + std::to_string(height_m));
  }
  // WGS-84 defining constants (NIMA TR8350.2, 2000).
  constexpr double kGammaEquator = 9.7803253359;  // m/s^2
  constexpr double kSomiglianaK = 0.00193185265241;
  constexpr double kE2 = 0.00669437999013;    // first eccentricity squared
  constexpr double kA = 6378137.0;            // semi-major axis, m
  constexpr double kF = 1.0 / 298.257223563;  // flattening
  constexpr double kM = 0.00344978650684;     // omega^2 a^2 b / GM
  const double phi = latitude_deg * M_PI / 180.0;
  const double s2 = std::sin(phi) * std::sin(phi);
  const double gamma0 = kGammaEquator * (1.0 + kSomiglianaK * s2) / std::sqrt(1.0 - kE2 * s2);
  // Second-order free-air correction (TR8350.2 eq. 4-3).
  const double h = height_m;
  return gamma0 * (1.0 - 2.0 / kA * (1.0 + kF + kM - 2.0 * kF * s2) * h + 3.0 / (kA * kA) * h * h);
}

}  // namespace accelcal
