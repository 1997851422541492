// The calibration reader on any text, with the round-trip oracle: only io::FormatError may
// leave the reader; what the writer emits from an accepted file must load again and be written
// identically (a fixed point), and the correction of a reading in the sensor's range is finite.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "io/calibration_json.hpp"
#include "io/format_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace accelcal;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Calibration cal;
  try {
    cal = io::parse_calibration(text, "fuzz.json");
  } catch (const io::FormatError&) {
    return 0;
  }
  const std::string written = io::calibration_to_text(cal);                  // must not throw
  const Calibration again = io::parse_calibration(written, "written.json");  // must load
  if (io::calibration_to_text(again) != written)
    std::abort();
  const double reading = cal.input_units == InputUnits::kG ? 2.0 : 1000.0;
  if (!cal.apply(Eigen::Vector3d(reading, -reading, reading), 25.0).allFinite())
    std::abort();
  return 0;
}
