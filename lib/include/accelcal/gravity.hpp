// Local gravity: the magnitude every static reading must have after correction.
#pragma once

namespace accelcal {

inline constexpr double kStandardGravity = 9.80665;  // m/s^2, CGPM 1901

// Normal gravity on the WGS-84 ellipsoid (Somigliana) with the free-air height correction.
// latitude in degrees (-90..90), height in metres above the ellipsoid. Throws accelcal::Error
// for a latitude out of range or a non-finite argument.
double wgs84_gravity(double latitude_deg, double height_m);

}  // namespace accelcal
