// A file descriptor that closes itself: move-only, so exactly one owner closes it. Every fd
// the daemon and lib/io open is held by one of these.
#pragma once

#include <unistd.h>

#include <utility>

namespace accelcal {

class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept {
    if (this != &other)
      reset(std::exchange(other.fd_, -1));
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }

  int get() const noexcept { return fd_; }
  explicit operator bool() const noexcept { return fd_ >= 0; }
  int release() noexcept { return std::exchange(fd_, -1); }
  // Closes now and returns close()'s result (0 or -1 with errno), for callers that must know.
  int close() noexcept {
    const int rc = fd_ >= 0 ? ::close(fd_) : 0;
    fd_ = -1;
    return rc;
  }
  // Closes the held fd (if any) and takes `fd`.
  void reset(int fd = -1) noexcept {
    close();
    fd_ = fd;
  }

 private:
  int fd_ = -1;
};

}  // namespace accelcal
