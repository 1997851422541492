// The CSV sample reader on any text: only io::FormatError may leave it, and every sample it
// accepts is finite with time never going backwards.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "io/format_error.hpp"
#include "io/sample_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  accelcal::io::SampleFile file;
  try {
    file = accelcal::io::parse_samples(text, "fuzz.csv");
  } catch (const accelcal::io::FormatError&) {
    return 0;
  }
  double last_t = -INFINITY;
  for (const auto& s : file.samples) {
    if (!std::isfinite(s.t_s) || !s.v.allFinite() || s.t_s < last_t)
      std::abort();
    last_t = s.t_s;
  }
  return 0;
}
