// The client-side decoder (accelctl, the MQTT bridge, C++ clients) on any line a daemon, or
// something posing as one, can send: only accelcal::Error may leave it, and a decoded message
// encodes to a line that decodes again.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "accelcal/error.hpp"
#include "protocol/codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace accelcal::protocol;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  Message message;
  try {
    message = decode(line);
  } catch (const accelcal::Error&) {
    return 0;
  }
  const std::string encoded = encode(message);
  (void)decode(encoded);  // must not throw: the encoder writes only what the decoder reads
  return 0;
}
