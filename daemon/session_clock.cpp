#include "daemon/session_clock.hpp"

#include <algorithm>

#include "daemon/loop_sources.hpp"

namespace accelcal::daemon {

namespace {

class LoopTimer final : public SessionTimer {
 public:
  LoopTimer(EventLoop& loop, std::string name, std::function<void()> on_fire)
      : loop_(loop), on_fire_(std::move(on_fire)) {
    loop_.add_fd(
        timer_.fd(), EPOLLIN,
        [this](std::uint32_t) {
          if (timer_.consume() > 0)
            on_fire_();
        },
        std::move(name));
  }
  ~LoopTimer() override { loop_.remove_fd(timer_.fd()); }
  LoopTimer(const LoopTimer&) = delete;
  LoopTimer& operator=(const LoopTimer&) = delete;

  void arm(std::chrono::nanoseconds after) override {
    // A zero first expiry would disarm a timerfd: the soonest is 1 ns.
    timer_.arm(std::max(after, std::chrono::nanoseconds(1)), std::chrono::nanoseconds(0));
  }
  void disarm() override { timer_.disarm(); }

 private:
  EventLoop& loop_;
  std::function<void()> on_fire_;
  TimerFd timer_;
};

}  // namespace

std::unique_ptr<SessionTimer> LoopClock::make_timer(std::string name,
                                                    std::function<void()> on_fire) {
  return std::make_unique<LoopTimer>(loop_, std::move(name), std::move(on_fire));
}

}  // namespace accelcal::daemon
