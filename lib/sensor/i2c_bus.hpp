// The one thing the MPU6050 driver needs from a bus: SMBus-style register transfers to a 7-bit
// address. LinuxI2cBus (linux_i2c_bus.hpp) talks to /dev/i2c-N; SimChip (sim_chip.hpp) is a
// simulated MPU6050 behind the same interface, so the driver runs unchanged on both.
//
// Transfers never throw and never log: they return 0 or a positive errno value (ENXIO and
// EREMOTEIO: nothing acknowledged; EIO; ETIMEDOUT; ...), because they run on the sample path.
// i2c_errors.hpp turns an errno into the explanation a user needs at set-up time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace accelcal::sensor {

// The largest I2C-block transfer SMBus allows (I2C_SMBUS_BLOCK_MAX): what the Raspberry Pi's
// controller and the kernel's i2c-stub both support. Longer reads are split by the caller.
inline constexpr std::size_t kMaxBlockBytes = 32;

class I2cBus {
 public:
  virtual ~I2cBus() = default;

  // The bus as users name it, for messages: "/dev/i2c-1", "sim".
  virtual const std::string& name() const = 0;

  // Is anything acknowledging `address`? (an SMBus receive-byte, as `i2cdetect -r` does).
  [[nodiscard]] virtual int probe(std::uint8_t address) noexcept = 0;
  // SMBus read/write byte data: one register.
  [[nodiscard]] virtual int read_byte(std::uint8_t address, std::uint8_t reg,
                                      std::uint8_t& value) noexcept = 0;
  [[nodiscard]] virtual int write_byte(std::uint8_t address, std::uint8_t reg,
                                       std::uint8_t value) noexcept = 0;
  // I2C-block read of out.size() (1..kMaxBlockBytes) bytes starting at `reg`; EINVAL otherwise.
  [[nodiscard]] virtual int read_block(std::uint8_t address, std::uint8_t reg,
                                       std::span<std::uint8_t> out) noexcept = 0;

 protected:
  I2cBus() = default;
  I2cBus(const I2cBus&) = default;
  I2cBus& operator=(const I2cBus&) = default;
};

}  // namespace accelcal::sensor
