// The `gyro` object of the calibration file (docs/calibration-format.md): a GyroCalibration to
// JSON and back. Reading validates what it uses (matrix, bias, input_units) and throws
// io::FormatError naming the file and the field's path ('gyro'.'matrix'[1][2]).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "accelcal/gyro_calibration.hpp"

namespace accelcal::io {

// Throws accelcal::Error when the matrix or bias is not finite.
nlohmann::ordered_json gyro_calibration_to_json(const GyroCalibration& gyro);

// `j` is the `gyro` object itself; `source` names the document in messages.
GyroCalibration gyro_calibration_from_json(const nlohmann::json& j, const std::string& source);

// The `gyro` object of a calibration file, or nullopt when it has none. Throws
// accelcal::SystemError when the file cannot be read, io::FormatError for bad content.
std::optional<GyroCalibration> load_gyro_calibration(const std::filesystem::path& path);

// The `gyro` object of a calibration file exactly as written (every field, in its order), once
// validated as load_gyro_calibration does; nullopt when the file has none. For carrying a gyro
// calibration from one file into the next unchanged. Throws as load_gyro_calibration.
std::optional<nlohmann::ordered_json> load_gyro_object(const std::filesystem::path& path);

}  // namespace accelcal::io
