// Turns debounced level changes of the button into presses: short (released before the
// long-press time) or long (held that long; reported at that moment, while still held, so the
// operator sees the cancel happen without having to guess when to let go).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>

#include "daemon/gpio/debouncer.hpp"

namespace accelcal::gpio {

enum class PressKind { short_press, long_press };
std::string_view to_string(PressKind kind);

struct Press {
  PressKind kind = PressKind::short_press;
  std::int64_t pressed_at_ns = 0;  // CLOCK_MONOTONIC, the first edge of the press
  std::int64_t held_ns = 0;        // how long it was held (for a long press: until reported)
};

class PressClassifier {
 public:
  explicit PressClassifier(std::chrono::nanoseconds long_press);

  // A debounced change. Returns the short press on release; a release after a long press that
  // was not polled in time returns the long press instead (decided by the edge timestamps).
  std::optional<Press> on_change(const LevelChange& change);
  // While held: when the press becomes long.
  std::optional<std::int64_t> deadline_ns() const;
  std::optional<Press> poll(std::int64_t now_ns);

  bool held() const { return held_; }

 private:
  std::int64_t long_ns_;
  bool held_ = false;
  bool long_reported_ = false;
  std::int64_t pressed_at_ns_ = 0;
};

}  // namespace accelcal::gpio
