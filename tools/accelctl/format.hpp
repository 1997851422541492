// How accelctl shows the daemon's messages to a person (the --json forms print the lines as
// they came).
#pragma once

#include <string>

#include "accelcal/calibration.hpp"
#include "protocol/messages.hpp"

namespace accelcal::accelctl {

std::string format_status(const protocol::Status& s);
// "ok: residual +0.12 mg (spread 0.31 mg) at 31.2 C, predicted error 0.45 mg: <why>"
std::string format_health(const protocol::Health& h);
std::string format_sample(const protocol::Sample& s);
std::string format_progress(const protocol::CalProgress& p);
// The stored calibration as a short report (matrix, bias, quality, when and from what).
std::string format_calibration(const nlohmann::json& calibration);
// The HISTORY reply as a table: number, created, predicted error, residual, holds, temperature.
std::string format_history(const protocol::History& h);
// A bar of `width` cells filled to `fraction` (0..1): "[#####.....]".
std::string progress_bar(double fraction, int width);
// Angle in degrees between two directions (NaN if either is zero).
double angle_deg(const protocol::Vector3& a, const protocol::Vector3& b);

}  // namespace accelcal::accelctl
