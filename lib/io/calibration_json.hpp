// The calibration file's JSON form (docs/calibration-format.md): accelcal::Calibration to JSON
// and back. Reading validates every field (type, size, finite numbers, known model and units,
// format and version) and throws io::FormatError naming the file and the field's path, e.g.
// "cal.json: field 'matrix'[1][2]: expected a finite number, got null". A field without a value
// (an unmeasured temperature, an unbounded predicted error) is left out, never null.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

#include "accelcal/calibration.hpp"

namespace accelcal::io {

inline constexpr std::string_view kCalibrationFormatName = "accelcal-calibration";

// Throws accelcal::Error when a value that must be written is not finite (matrix, bias,
// gravity, an orientation's mean or variance): such a calibration is a bug upstream.
nlohmann::ordered_json calibration_to_json(const Calibration& cal);

// `source` names the document in messages (a file name, "CAL_RESULT").
Calibration calibration_from_json(const nlohmann::json& j, const std::string& source);

// Pretty-printed JSON (2-space indent) ending in a newline: the file's exact content.
std::string calibration_to_text(const Calibration& cal);
// The same printer for a document built from calibration_to_json plus more (e.g. `gyro`).
std::string json_to_text(const nlohmann::ordered_json& document);

// Parses and validates a whole document. A syntax error gives "source:line:column: invalid
// JSON: ..." (io::FormatError with line() and column() set).
Calibration parse_calibration(std::string_view text, const std::string& source);

}  // namespace accelcal::io

namespace accelcal {
// nlohmann_json's ADL hooks, so `json j = cal;` and `j.get<Calibration>()` work (e.g. inside a
// protocol message). from_json names the document "calibration" in its errors.
void to_json(nlohmann::json& j, const Calibration& cal);
void to_json(nlohmann::ordered_json& j, const Calibration& cal);
void from_json(const nlohmann::json& j, Calibration& cal);
}  // namespace accelcal
