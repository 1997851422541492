// The feeder's own view of /dev/i2c-N: plain SMBus byte transfers and one I2C-block write
// (what i2c-stub offers), with errors returned as -errno. It never throws on a transfer: the
// adapter vanishing under it (rmmod i2c-stub) is an expected event.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace accelcal::vmtest {

class StubBus {
 public:
  StubBus() = default;
  StubBus(const StubBus&) = delete;
  StubBus& operator=(const StubBus&) = delete;
  ~StubBus() { close(); }

  // 0 or -errno.
  int open(const std::string& path, std::uint8_t address);
  void close();
  bool is_open() const { return fd_ >= 0; }

  int read_byte(std::uint8_t reg);  // the value (0..255) or -errno
  int write_byte(std::uint8_t reg, std::uint8_t value);
  // Up to 32 bytes from `reg` on in one transfer; the count read or -errno.
  int read_block(std::uint8_t reg, std::span<std::uint8_t> out);
  // Up to 32 bytes from `reg` on in one transfer (atomic against the daemon's block reads).
  int write_block(std::uint8_t reg, std::span<const std::uint8_t> bytes);

 private:
  int fd_ = -1;
};

}  // namespace accelcal::vmtest
