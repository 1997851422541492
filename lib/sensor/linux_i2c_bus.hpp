// The Linux i2c-dev bus: /dev/i2c-N, I2C_SLAVE to pick the address, I2C_FUNCS to check what the
// adapter can do, and SMBus transfers through the I2C_SMBUS ioctl (byte data, receive byte, and
// I2C-block reads of up to 32 bytes: what the Raspberry Pi's controller and the kernel's
// i2c-stub both support; no plain I2C_RDWR is used).
#pragma once

#include <cstdint>
#include <string>

#include "accelcal/unique_fd.hpp"
#include "sensor/i2c_bus.hpp"

namespace accelcal::sensor {

// The adapter capabilities (I2C_FUNC_* bits) accelcal needs, with their names for messages.
struct AdapterFunctions {
  unsigned long bits = 0;
  bool read_byte_data() const;
  bool write_byte_data() const;
  bool read_i2c_block() const;
  bool read_byte() const;  // receive byte (probe)
  // "SMBus read byte data, I2C-block read" or empty when nothing required is missing.
  std::string missing_required() const;
};

class LinuxI2cBus final : public I2cBus {
 public:
  // Opens `path` ("/dev/i2c-1") and queries I2C_FUNCS. Throws accelcal::SystemError explaining
  // the errno (ENOENT: enable I2C on the board; EACCES: join group i2c; ENOTTY: not an I2C
  // adapter) or accelcal::Error naming the transfer types the adapter lacks.
  explicit LinuxI2cBus(std::string path);
  // Move-only (the UniqueFd): a moved-from bus answers every transfer with EBADF.
  LinuxI2cBus(LinuxI2cBus&& other) noexcept = default;
  LinuxI2cBus& operator=(LinuxI2cBus&& other) noexcept = default;

  const std::string& name() const override { return path_; }
  const AdapterFunctions& functions() const { return functions_; }

  [[nodiscard]] int probe(std::uint8_t address) noexcept override;
  [[nodiscard]] int read_byte(std::uint8_t address, std::uint8_t reg,
                              std::uint8_t& value) noexcept override;
  [[nodiscard]] int write_byte(std::uint8_t address, std::uint8_t reg,
                               std::uint8_t value) noexcept override;
  [[nodiscard]] int read_block(std::uint8_t address, std::uint8_t reg,
                               std::span<std::uint8_t> out) noexcept override;

 private:
  int select(std::uint8_t address) noexcept;  // I2C_SLAVE, only when the address changes

  std::string path_;
  UniqueFd fd_;
  int selected_address_ = -1;  // the I2C_SLAVE address set on fd_, -1 for none yet
  AdapterFunctions functions_;
};

}  // namespace accelcal::sensor
