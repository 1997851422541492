// The button's whole decision path on timestamps alone: raw edges -> debounce -> short/long
// press. Decisions depend only on the kernel's edge timestamps and the times poll() is called
// with, never on when the loop happened to wake up, so they are tested on synthetic timings.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "daemon/gpio/debouncer.hpp"
#include "daemon/gpio/press_classifier.hpp"

namespace accelcal::gpio {

class ButtonLogic {
 public:
  // software_debounce 0 when the kernel already debounces.
  ButtonLogic(std::chrono::nanoseconds software_debounce, std::chrono::nanoseconds long_press,
              bool initially_pressed = false);

  // A raw edge; returns the presses it completes (a late read can complete more than one).
  std::vector<Press> on_edge(const LevelChange& edge);
  // Advances time; returns a settled short press or a long press that became due.
  std::vector<Press> poll(std::int64_t now_ns);
  std::optional<std::int64_t> deadline_ns() const;

  bool pressed() const { return classifier_.held(); }
  std::uint64_t bounces_suppressed() const { return debouncer_.bounces_suppressed(); }

 private:
  void settle(std::int64_t now_ns, std::vector<Press>& out);

  Debouncer debouncer_;
  PressClassifier classifier_;
};

}  // namespace accelcal::gpio
