// Software debounce of a mechanical contact, for chips and libgpiod versions without the
// kernel's debounce: a change of level counts once the raw line has stayed at the new level for
// the whole period. The settled change carries the time of its FIRST raw edge, so a press
// measures from the moment the contact closed, not from when the bouncing stopped.
//
// Pure logic on CLOCK_MONOTONIC nanoseconds: the caller feeds raw edges and calls poll() at
// deadline_ns() (from a timerfd). Period 0 passes changes straight through.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

namespace accelcal::gpio {

// A level change of a line in its logical sense (active = pressed, after active-low).
struct LevelChange {
  std::int64_t t_ns = 0;
  bool active = false;
};

class Debouncer {
 public:
  explicit Debouncer(std::chrono::nanoseconds period, bool initially_active = false);

  // One raw edge as the kernel reported it (bounces included).
  void on_edge(const LevelChange& edge);
  // When poll() must next run; nullopt while nothing is pending.
  std::optional<std::int64_t> deadline_ns() const;
  // The settled change, once the line has been quiet for the period; nullopt otherwise (also
  // when it bounced back to the level already reported).
  std::optional<LevelChange> poll(std::int64_t now_ns);

  bool active() const { return stable_; }
  // The first raw edge of a burst that has not settled yet.
  std::optional<std::int64_t> pending_since_ns() const {
    return pending_ ? std::optional<std::int64_t>(burst_start_ns_) : std::nullopt;
  }
  // Raw edges that did not lead to a reported change (a measure of the contact's bounce).
  std::uint64_t bounces_suppressed() const { return suppressed_; }

 private:
  std::int64_t period_ns_;
  bool stable_;
  bool raw_;
  bool pending_ = false;
  std::int64_t burst_start_ns_ = 0;
  std::int64_t last_edge_ns_ = 0;
  std::uint64_t edges_in_burst_ = 0;
  std::uint64_t suppressed_ = 0;
};

}  // namespace accelcal::gpio
