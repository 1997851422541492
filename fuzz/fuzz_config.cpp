// The daemon's configuration reader on any TOML text: only accelcal::Error may leave it.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "accelcal/error.hpp"
#include "daemon/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)accelcal::daemon::parse_config(text, "fuzz.toml");
  } catch (const accelcal::Error&) {
  }
  return 0;
}
