#include "io/calibration_file.hpp"

#include "io/atomic_file.hpp"
#include "io/calibration_json.hpp"
#include "io/input_limits.hpp"
#include "io/whole_file.hpp"

namespace accelcal::io {

Calibration load_calibration(const std::filesystem::path& path) {
  const std::string text = read_whole_file(path.string(), kMaxCalibrationFileBytes);
  return parse_calibration(text, path.string());
}

void save_calibration(const std::filesystem::path& path, const Calibration& cal) {
  const std::string text = calibration_to_text(cal);  // may throw: nothing written yet
  write_file_atomically(path, text);
}

}  // namespace accelcal::io
