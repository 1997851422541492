// Turning a failed I2C transfer into a message a user can act on: where it happened (bus,
// address, register) and what the errno means on a Raspberry Pi or any i2c-dev adapter.
// For set-up paths only; the sample path keeps errno values in counters.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace accelcal::sensor {

// "/dev/i2c-1 address 0x68" or "/dev/i2c-1 address 0x68 register 0x75 (WHO_AM_I)".
// `register_name` may be empty.
std::string i2c_where(std::string_view bus, std::uint8_t address,
                      std::optional<std::uint8_t> reg = std::nullopt,
                      std::string_view register_name = {});

// What `errnum` means for a transfer to `address` and what to check, e.g. for ENXIO/EREMOTEIO
// "no device acknowledged address 0x68: check the wiring ... AD0 ...".
std::string explain_transfer_errno(int errnum, std::uint8_t address);

// What `errnum` means when opening `bus` (ENOENT: enable I2C; EACCES: join group i2c; ...).
std::string explain_open_errno(int errnum, std::string_view bus);

// Throws accelcal::SystemError naming bus, address and register with the explanation.
[[noreturn]] void throw_transfer_error(std::string_view bus, std::uint8_t address,
                                       std::optional<std::uint8_t> reg, const std::string& action,
                                       int errnum);

}  // namespace accelcal::sensor
