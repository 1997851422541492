// Reads accelerometer samples from text: columns t (s), ax, ay, az, optionally the gyroscope's
// gx, gy, gz (any units; 7 columns), and an optional temperature last (degrees C), separated by
// commas, semicolons or whitespace; an optional header line; `#` comments. A comment `# units:
// g|mps2|counts|raw` (as SampleWriter writes) is reported so a recording can say what it holds.
// Every error names file:line:column.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/sample.hpp"

namespace accelcal::io {

struct SampleFile {
  std::string source;  // the name errors use ("-" reads as "<stdin>")
  std::vector<Sample> samples;
  std::vector<std::uint32_t> lines;       // line number (1-based) of each sample, for messages
  std::vector<Eigen::Vector3d> gyro;      // gx gy gz of each sample (7 or 8 columns), else empty
  bool has_temperature = false;           // 5 or 8 columns
  std::optional<InputUnits> units;        // from a `# units:` comment, if any
  std::vector<std::string> column_names;  // from the header line, empty without one
};

// Parses `text`; `source` names it in errors. Throws io::FormatError for empty input (no
// samples), a non-numeric field, NaN or infinity, a wrong column count (4, 5, 7 or 8, and the
// same on every line), or time going backwards.
SampleFile parse_samples(std::string_view text, const std::string& source);

// Reads the whole file (or standard input for "-") and parses it. Throws accelcal::SystemError
// when the file cannot be read, io::FormatError for bad content.
SampleFile read_samples(const std::string& path);

}  // namespace accelcal::io
