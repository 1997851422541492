// The daemon's command parser on any line a client can send: only accelcal::Error may leave it,
// and what it accepts formats back to a line that parses to the same command.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "accelcal/error.hpp"
#include "protocol/command.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace accelcal::protocol;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  Command command;
  try {
    command = parse_command(line);
  } catch (const accelcal::Error&) {
    return 0;
  }
  std::string again = format_command(command);
  if (!again.empty() && again.back() == '\n')
    again.pop_back();
  const Command reparsed = parse_command(again);  // must not throw
  if (reparsed.kind != command.kind || reparsed.watch.enable != command.watch.enable ||
      reparsed.watch.raw != command.watch.raw || reparsed.watch.binary != command.watch.binary ||
      reparsed.watch.shm != command.watch.shm)
    std::abort();
  return 0;
}
