// Wall-clock time for files (the engine itself runs on CLOCK_MONOTONIC): the ISO 8601 form the
// calibration file's `created_utc` uses, and a compact form for file names.
#pragma once

#include <chrono>
#include <string>

namespace accelcal::io {

// "2026-12-12T09:30:00Z"
std::string utc_timestamp(
    std::chrono::system_clock::time_point t = std::chrono::system_clock::now());
// "20261212T093000Z" (for names like calibration.json.bad-20261212T093000Z)
std::string utc_compact_timestamp(
    std::chrono::system_clock::time_point t = std::chrono::system_clock::now());

}  // namespace accelcal::io
