#include "stub_bus.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace accelcal::vmtest {
namespace {

int smbus(int fd, char read_write, std::uint8_t command, int size, i2c_smbus_data* data) {
  i2c_smbus_ioctl_data args{};
  args.read_write = read_write;
  args.command = command;
  args.size = size;
  args.data = data;
  return ::ioctl(fd, I2C_SMBUS, &args) < 0 ? -errno : 0;
}

}  // namespace

int StubBus::open(const std::string& path, std::uint8_t address) {
  close();
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0)
    return -errno;
  if (::ioctl(fd, I2C_SLAVE, static_cast<unsigned long>(address)) < 0) {
    const int err = errno;
    ::close(fd);
    return -err;
  }
  fd_ = fd;
  return 0;
}

void StubBus::close() {
  if (fd_ >= 0)
    ::close(fd_);
  fd_ = -1;
}

int StubBus::read_byte(std::uint8_t reg) {
  i2c_smbus_data data{};
  const int r = smbus(fd_, I2C_SMBUS_READ, reg, I2C_SMBUS_BYTE_DATA, &data);
  return r < 0 ? r : data.byte;
}

int StubBus::write_byte(std::uint8_t reg, std::uint8_t value) {
  i2c_smbus_data data{};
  data.byte = value;
  return smbus(fd_, I2C_SMBUS_WRITE, reg, I2C_SMBUS_BYTE_DATA, &data);
}

int StubBus::read_block(std::uint8_t reg, std::span<std::uint8_t> out) {
  i2c_smbus_data data{};
  const std::size_t n = std::min<std::size_t>(out.size(), I2C_SMBUS_BLOCK_MAX);
  data.block[0] = static_cast<std::uint8_t>(n);
  const int r = smbus(fd_, I2C_SMBUS_READ, reg, I2C_SMBUS_I2C_BLOCK_DATA, &data);
  if (r < 0)
    return r;
  std::copy_n(data.block + 1, n, out.begin());
  return static_cast<int>(n);
}

int StubBus::write_block(std::uint8_t reg, std::span<const std::uint8_t> bytes) {
  i2c_smbus_data data{};
  const std::size_t n = std::min<std::size_t>(bytes.size(), I2C_SMBUS_BLOCK_MAX);
  data.block[0] = static_cast<std::uint8_t>(n);
  std::copy_n(bytes.begin(), n, data.block + 1);
  return smbus(fd_, I2C_SMBUS_WRITE, reg, I2C_SMBUS_I2C_BLOCK_DATA, &data);
}

}  // namespace accelcal::vmtest
