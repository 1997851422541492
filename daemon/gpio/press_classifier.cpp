#include "daemon/gpio/press_classifier.hpp"

namespace accelcal::gpio {

std::string_view to_string(PressKind kind) {
  return kind == PressKind::short_press ? "short press" : "long press";
}

PressClassifier::PressClassifier(std::chrono::nanoseconds long_press)
    : long_ns_(long_press.count()) {}

std::optional<Press> PressClassifier::on_change(const LevelChange& change) {
  if (change.active) {
    // A second press edge without a release (an edge lost in the kernel's queue) restarts.
    held_ = true;
    long_reported_ = false;
    pressed_at_ns_ = change.t_ns;
    return std::nullopt;
  }
  if (!held_)
    return std::nullopt;  // release without a press we saw (held at start-up)
  held_ = false;
  if (long_reported_)
    return std::nullopt;
  const std::int64_t held_ns = change.t_ns - pressed_at_ns_;
  const PressKind kind = held_ns >= long_ns_ ? PressKind::long_press : PressKind::short_press;
  return Press{kind, pressed_at_ns_, held_ns};
}

std::optional<std::int64_t> PressClassifier::deadline_ns() const {
  if (!held_ || long_reported_)
    return std::nullopt;
  return pressed_at_ns_ + long_ns_;
}

std::optional<Press> PressClassifier::poll(std::int64_t now_ns) {
  const auto deadline = deadline_ns();
  if (!deadline || now_ns < *deadline)
    return std::nullopt;
  long_reported_ = true;
  return Press{PressKind::long_press, pressed_at_ns_, now_ns - pressed_at_ns_};
}

}  // namespace accelcal::gpio
