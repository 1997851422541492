// The timers the calibration session needs (its timeout, the end of a brief success or failure
// indication), as an interface: on the daemon's event loop a LoopClock (timerfds), in unit tests
// a clock the test advances by hand, so the session's whole state machine runs synchronously.
//
//   LoopClock clock(loop);
//   auto timeout = clock.make_timer("session timeout", [&] { session_times_out(); });
//   timeout->arm(std::chrono::seconds(600));  // fires once, on the loop; re-arming replaces it
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "daemon/event_loop.hpp"

namespace accelcal::daemon {

class SessionTimer {
 public:
  virtual ~SessionTimer() = default;
  // Fires once after `after` (replacing an earlier arm). Zero or negative: fires at once.
  virtual void arm(std::chrono::nanoseconds after) = 0;
  virtual void disarm() = 0;
};

class SessionClock {
 public:
  virtual ~SessionClock() = default;
  // A timer that calls `on_fire` (on the caller's thread of events) each time it expires.
  virtual std::unique_ptr<SessionTimer> make_timer(std::string name,
                                                   std::function<void()> on_fire) = 0;
};

// Timers as timerfds on the event loop. Outlives the timers it made.
class LoopClock final : public SessionClock {
 public:
  explicit LoopClock(EventLoop& loop) : loop_(loop) {}
  std::unique_ptr<SessionTimer> make_timer(std::string name,
                                           std::function<void()> on_fire) override;

 private:
  EventLoop& loop_;
};

}  // namespace accelcal::daemon
