#include "sensor/linux_i2c_bus.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "accelcal/error.hpp"
#include "sensor/i2c_errors.hpp"

namespace accelcal::sensor {

bool AdapterFunctions::read_byte_data() const {
  return bits & I2C_FUNC_SMBUS_READ_BYTE_DATA;
}
bool AdapterFunctions::write_byte_data() const {
  return bits & I2C_FUNC_SMBUS_WRITE_BYTE_DATA;
}
bool AdapterFunctions::read_i2c_block() const {
  return bits & I2C_FUNC_SMBUS_READ_I2C_BLOCK;
}
bool AdapterFunctions::read_byte() const {
  return bits & I2C_FUNC_SMBUS_READ_BYTE;
}

std::string AdapterFunctions::missing_required() const {
  std::string missing;
  auto add = [&missing](bool present, const char* name) {
    if (present)
      return;
    if (!missing.empty())
      missing += ", ";
    missing += name;
  };
  add(read_byte_data(), "SMBus read byte data");
  add(write_byte_data(), "SMBus write byte data");
  add(read_i2c_block(), "SMBus I2C-block read");
  return missing;
}

namespace {
// One I2C_SMBUS ioctl; returns 0 or errno.
int smbus_access(int fd, char read_write, std::uint8_t command, int size,
                 i2c_smbus_data* data) noexcept {
  i2c_smbus_ioctl_data args{};
  args.read_write = read_write;
  args.command = command;
  args.size = size;
  args.data = data;
  return ::ioctl(fd, I2C_SMBUS, &args) < 0 ? errno : 0;
}
}  // namespace

LinuxI2cBus::LinuxI2cBus(std::string path)
    : path_(std::move(path)), fd_(::open(path_.c_str(), O_RDWR | O_CLOEXEC)) {
  if (!fd_) {
    const int err = errno;
    throw SystemError(path_, explain_open_errno(err, path_), err);
  }
  unsigned long bits = 0;
  if (::ioctl(fd_.get(), I2C_FUNCS, &bits) < 0) {
    const int err = errno;
    throw SystemError(path_, "I2C_FUNCS: " + explain_open_errno(err, path_), err);
  }
  functions_.bits = bits;
  if (auto missing = functions_.missing_required(); !missing.empty()) {
    throw Error(path_, "the adapter lacks " + missing +
                           ", which the MPU6050 driver needs (check `i2cdetect -F` for what it "
                           "supports)");
  }
}

int LinuxI2cBus::select(std::uint8_t address) noexcept {
  if (!fd_)
    return EBADF;
  if (selected_address_ == address)
    return 0;
  if (::ioctl(fd_.get(), I2C_SLAVE, static_cast<unsigned long>(address)) < 0)
    return errno;
  selected_address_ = address;
  return 0;
}

int LinuxI2cBus::probe(std::uint8_t address) noexcept {
  if (int err = select(address))
    return err;
  i2c_smbus_data data{};
  if (functions_.read_byte())
    return smbus_access(fd_.get(), I2C_SMBUS_READ, 0, I2C_SMBUS_BYTE, &data);
  // No receive-byte: read register 0 instead (harmless on the parts accelcal looks for).
  return smbus_access(fd_.get(), I2C_SMBUS_READ, 0, I2C_SMBUS_BYTE_DATA, &data);
}

int LinuxI2cBus::read_byte(std::uint8_t address, std::uint8_t reg, std::uint8_t& value) noexcept {
  if (int err = select(address))
    return err;
  i2c_smbus_data data{};
  if (int err = smbus_access(fd_.get(), I2C_SMBUS_READ, reg, I2C_SMBUS_BYTE_DATA, &data))
    return err;
  value = data.byte;
  return 0;
}

int LinuxI2cBus::write_byte(std::uint8_t address, std::uint8_t reg, std::uint8_t value) noexcept {
  if (int err = select(address))
    return err;
  i2c_smbus_data data{};
  data.byte = value;
  return smbus_access(fd_.get(), I2C_SMBUS_WRITE, reg, I2C_SMBUS_BYTE_DATA, &data);
}

int LinuxI2cBus::read_block(std::uint8_t address, std::uint8_t reg,
                            std::span<std::uint8_t> out) noexcept {
  if (out.empty() || out.size() > kMaxBlockBytes)
    return EINVAL;
  if (int err = select(address))
    return err;
  i2c_smbus_data data{};
  data.block[0] = static_cast<std::uint8_t>(out.size());  // length requested
  if (int err = smbus_access(fd_.get(), I2C_SMBUS_READ, reg, I2C_SMBUS_I2C_BLOCK_DATA, &data))
    return err;
  if (data.block[0] != out.size())
    return EIO;  // short read
  std::memcpy(out.data(), &data.block[1], out.size());
  return 0;
}

}  // namespace accelcal::sensor
