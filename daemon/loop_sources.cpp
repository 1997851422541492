#include "daemon/loop_sources.hpp"

#include <signal.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>

#include <algorithm>
#include <cerrno>

#include "accelcal/error.hpp"

namespace accelcal::daemon {

namespace {
timespec to_timespec(std::chrono::nanoseconds ns) {
  return timespec{static_cast<time_t>(ns.count() / 1'000'000'000),
                  static_cast<long>(ns.count() % 1'000'000'000)};
}
}  // namespace

TimerFd::TimerFd() : fd_(::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC)) {
  if (!fd_)
    throw SystemError("timerfd", "cannot create timer", errno);
}

void TimerFd::arm(std::chrono::nanoseconds first, std::chrono::nanoseconds period) {
  grid_next_ns_ = -1;
  itimerspec spec{to_timespec(period), to_timespec(first)};
  if (::timerfd_settime(fd_.get(), 0, &spec, nullptr) != 0)
    throw SystemError("timerfd", "cannot arm timer", errno);
}

void TimerFd::arm_at(std::int64_t at_ns) {
  grid_next_ns_ = -1;
  itimerspec spec{{0, 0}, to_timespec(std::chrono::nanoseconds(std::max<std::int64_t>(at_ns, 1)))};
  if (::timerfd_settime(fd_.get(), TFD_TIMER_ABSTIME, &spec, nullptr) != 0)
    throw SystemError("timerfd", "cannot arm timer", errno);
}

void TimerFd::arm_on_grid(std::int64_t at_ns, std::int64_t period_ns) {
  if (period_ns <= 0) {
    arm_at(at_ns);
    return;
  }
  if (period_ns == grid_period_ns_ && at_ns == grid_next_ns_) {
    grid_next_ns_ += period_ns;  // the kernel fires then anyway
    return;
  }
  itimerspec spec{to_timespec(std::chrono::nanoseconds(period_ns)),
                  to_timespec(std::chrono::nanoseconds(std::max<std::int64_t>(at_ns, 1)))};
  if (::timerfd_settime(fd_.get(), TFD_TIMER_ABSTIME, &spec, nullptr) != 0)
    throw SystemError("timerfd", "cannot arm timer", errno);
  grid_period_ns_ = period_ns;
  grid_next_ns_ = at_ns + period_ns;
}

std::uint64_t TimerFd::consume() {
  std::uint64_t expirations = 0;
  if (::read(fd_.get(), &expirations, sizeof expirations) != sizeof expirations)
    return 0;
  return expirations;
}

SignalFd::SignalFd(std::initializer_list<int> signals) {
  sigset_t set;
  sigemptyset(&set);
  for (const int s : signals)
    sigaddset(&set, s);
  if (::sigprocmask(SIG_BLOCK, &set, nullptr) != 0)
    throw SystemError("signals", "cannot block", errno);
  fd_.reset(::signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC));
  if (!fd_)
    throw SystemError("signalfd", "cannot create", errno);
}

int SignalFd::consume() {
  signalfd_siginfo info{};
  if (::read(fd_.get(), &info, sizeof info) != sizeof info)
    return 0;
  return static_cast<int>(info.ssi_signo);
}

EventFd::EventFd() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (!fd_)
    throw SystemError("eventfd", "cannot create", errno);
}

void EventFd::notify() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto n = ::write(fd_.get(), &one, sizeof one);
}

std::uint64_t EventFd::consume() {
  std::uint64_t count = 0;
  if (::read(fd_.get(), &count, sizeof count) != sizeof count)
    return 0;
  return count;
}

}  // namespace accelcal::daemon
