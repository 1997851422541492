// Finding and requesting the configured lines, with messages that tell the operator what to do:
// a chip or line that does not exist lists what does; a busy line names who holds it (from the
// kernel's line info); a permission error names the group that owns the chip device.
#pragma once

#include <string>
#include <vector>

#include "daemon/gpio/chip_backend.hpp"
#include "daemon/gpio/gpio_config.hpp"

namespace accelcal::gpio {

// Every GPIO chip under /dev, sorted by name (chips that cannot be opened are left out).
std::vector<ChipInfo> list_chips();

// A configured chip ("gpiochip0", "/dev/gpiochip0", "0" or a label) to its device path.
// Throws accelcal::Error listing the chips that exist.
std::string resolve_chip_path(const std::string& chip, const std::string& where);

struct OpenedInput {
  InputRequest request;
  std::string description;  // "/dev/gpiochip0 (gpio-sim.0-node0) line 3"
};
struct OpenedOutput {
  OutputRequest request;
  std::string description;
};

// Throw accelcal::Error (or SystemError with errnum kept) with one of the messages above;
// where() is the config position of the line's section.
OpenedInput open_input(const LineAddress& address, const InputSettings& settings);
OpenedOutput open_output(const LineAddress& address, bool active_low, bool initial_active,
                         const std::string& consumer);

}  // namespace accelcal::gpio
