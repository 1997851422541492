// Small helpers both libgpiod adapters share (not part of the public interface).
#pragma once

#include <fcntl.h>

#include <cerrno>
#include <string>

#include "accelcal/error.hpp"

namespace accelcal::gpio::detail {

// Makes an event fd non-blocking so a read after a spurious wake-up returns EAGAIN.
inline void set_nonblocking(int fd, const std::string& where) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0)
    throw SystemError(where, "cannot make the line's event fd non-blocking", errno);
}

inline std::string line_where(const std::string& chip_path, unsigned offset) {
  return chip_path + " line " + std::to_string(offset);
}

}  // namespace accelcal::gpio::detail
