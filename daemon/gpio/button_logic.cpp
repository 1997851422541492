#include "daemon/gpio/button_logic.hpp"

#include <algorithm>

namespace accelcal::gpio {

ButtonLogic::ButtonLogic(std::chrono::nanoseconds software_debounce,
                         std::chrono::nanoseconds long_press, bool initially_pressed)
    : debouncer_(software_debounce, initially_pressed), classifier_(long_press) {}

void ButtonLogic::settle(std::int64_t now_ns, std::vector<Press>& out) {
  if (auto change = debouncer_.poll(now_ns)) {
    // A press that became long before its release settled was long.
    if (auto p = classifier_.poll(change->t_ns))
      out.push_back(*p);
    if (auto p = classifier_.on_change(*change))
      out.push_back(*p);
  }
  // While a burst is unsettled, time for the classifier stops at its first edge: that edge may
  // turn out to be the release.
  std::int64_t t = now_ns;
  if (const auto since = debouncer_.pending_since_ns())
    t = std::min(t, *since);
  if (auto p = classifier_.poll(t))
    out.push_back(*p);
}

std::vector<Press> ButtonLogic::on_edge(const LevelChange& edge) {
  std::vector<Press> out;
  // Whatever had settled before this edge settles at the edge's own time.
  settle(edge.t_ns, out);
  debouncer_.on_edge(edge);
  // With no software debounce the change is immediate.
  settle(edge.t_ns, out);
  return out;
}

std::vector<Press> ButtonLogic::poll(std::int64_t now_ns) {
  std::vector<Press> out;
  settle(now_ns, out);
  return out;
}

std::optional<std::int64_t> ButtonLogic::deadline_ns() const {
  const auto settle_at = debouncer_.deadline_ns();
  auto long_at = classifier_.deadline_ns();
  // A long press due after an unsettled burst began can only be decided once it settles.
  if (long_at && settle_at && *long_at > *debouncer_.pending_since_ns())
    long_at.reset();
  if (long_at && settle_at)
    return std::min(*long_at, *settle_at);
  return long_at ? long_at : settle_at;
}

}  // namespace accelcal::gpio
