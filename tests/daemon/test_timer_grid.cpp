// TimerFd::arm_on_grid on a real timerfd: it keeps firing on its grid without being re-armed,
// and a time off the grid replaces the schedule.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "daemon/loop_sources.hpp"
#include "sensor/clock.hpp"

namespace accelcal::daemon {
namespace {

using namespace std::chrono_literals;

std::int64_t now_ns() {
  return sensor::monotonic_now_ns();
}

TEST(TimerGrid, KeepsFiringOnItsGridWithoutReArming) {
  TimerFd timer;
  constexpr std::int64_t kPeriod = 2'000'000;
  const std::int64_t start = now_ns() + kPeriod;
  timer.arm_on_grid(start, kPeriod);
  // Asking for the grid's next times, as the driver does after each poll, keeps it running.
  timer.arm_on_grid(start + kPeriod, kPeriod);
  timer.arm_on_grid(start + 2 * kPeriod, kPeriod);
  std::this_thread::sleep_for(12ms);  // expiries at 2, 4, 6, 8, 10 ms at least
  EXPECT_GE(timer.consume(), 5u);
}

TEST(TimerGrid, AnOffGridTimeReplacesTheSchedule) {
  TimerFd timer;
  constexpr std::int64_t kPeriod = 1'000'000;
  timer.arm_on_grid(now_ns() + kPeriod, kPeriod);
  timer.arm_on_grid(now_ns() + 3600'000'000'000, kPeriod);  // e.g. the driver waits to retry
  std::this_thread::sleep_for(5ms);
  EXPECT_EQ(timer.consume(), 0u);
  timer.arm_at(now_ns());  // and a one-shot one leaves the grid too
  std::this_thread::sleep_for(5ms);
  EXPECT_EQ(timer.consume(), 1u);
}

}  // namespace
}  // namespace accelcal::daemon
