// Small RAII wrappers of the Linux fds the loop waits on: a periodic or one-shot timer
// (timerfd), the signals the daemon handles (signalfd) and a wake-up counter (eventfd) that
// worker threads use to hand results back to the loop.
#pragma once

#include <chrono>
#include <cstdint>
#include <initializer_list>

#include "accelcal/unique_fd.hpp"

namespace accelcal::daemon {

class TimerFd {
 public:
  TimerFd();  // CLOCK_MONOTONIC, non-blocking; throws accelcal::SystemError
  // Fires after `first`, then every `period` (zero period: once). Zero `first` disarms.
  void arm(std::chrono::nanoseconds first, std::chrono::nanoseconds period);
  // Fires once at the absolute CLOCK_MONOTONIC time `at_ns` (now if already past).
  void arm_at(std::int64_t at_ns);
  // Fires at `at_ns`, then every `period_ns` until re-armed. Asking again for exactly the next
  // time of that grid (a driver polling on a fixed grid does, every time it runs) costs no
  // system call: at 1 kHz that is a thousand timerfd_settime calls a second saved.
  void arm_on_grid(std::int64_t at_ns, std::int64_t period_ns);
  void disarm() { arm(std::chrono::nanoseconds(0), std::chrono::nanoseconds(0)); }
  // Expirations since the last call (0 if none; more than 1 means the loop fell behind).
  std::uint64_t consume();
  int fd() const { return fd_.get(); }

 private:
  UniqueFd fd_;
  std::int64_t grid_next_ns_ = -1;  // arm_on_grid(): the grid's next expiry after the pending one
  std::int64_t grid_period_ns_ = 0;
};

// Blocks the given signals for the process and delivers them through an fd.
class SignalFd {
 public:
  explicit SignalFd(std::initializer_list<int> signals);
  // The next pending signal number, or 0.
  int consume();
  int fd() const { return fd_.get(); }

 private:
  UniqueFd fd_;
};

// Thread-safe wake-up: notify() from any thread, consume() in the loop.
class EventFd {
 public:
  EventFd();
  void notify();  // async-signal-safe and lock-free
  std::uint64_t consume();
  int fd() const { return fd_.get(); }

 private:
  UniqueFd fd_;
};

}  // namespace accelcal::daemon
