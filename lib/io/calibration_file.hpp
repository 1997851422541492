// Calibration files on disk: load (validated, see calibration_json.hpp) and atomic save.
#pragma once

#include <filesystem>

#include "accelcal/calibration.hpp"

namespace accelcal::io {

// Throws accelcal::SystemError when the file cannot be read, io::FormatError when its content
// is not a valid calibration (the message names the file and the line:column or field).
Calibration load_calibration(const std::filesystem::path& path);

// Writes atomically (atomic_file.hpp): the old file is untouched on any failure, including a
// calibration that cannot be serialised (accelcal::Error before any file is touched).
void save_calibration(const std::filesystem::path& path, const Calibration& cal);

}  // namespace accelcal::io
