#include "daemon/gpio/debouncer.hpp"

namespace accelcal::gpio {

Debouncer::Debouncer(std::chrono::nanoseconds period, bool initially_active)
    : period_ns_(period.count()), stable_(initially_active), raw_(initially_active) {}

void Debouncer::on_edge(const LevelChange& edge) {
  if (!pending_) {
    pending_ = true;
    burst_start_ns_ = edge.t_ns;
    edges_in_burst_ = 0;
  }
  ++edges_in_burst_;
  raw_ = edge.active;
  last_edge_ns_ = edge.t_ns;
}

std::optional<std::int64_t> Debouncer::deadline_ns() const {
  if (!pending_)
    return std::nullopt;
  return last_edge_ns_ + period_ns_;
}

std::optional<LevelChange> Debouncer::poll(std::int64_t now_ns) {
  if (!pending_ || now_ns < last_edge_ns_ + period_ns_)
    return std::nullopt;
  pending_ = false;
  if (raw_ == stable_) {
    suppressed_ += edges_in_burst_;  // bounced and came back: nothing happened
    return std::nullopt;
  }
  suppressed_ += edges_in_burst_ - 1;
  stable_ = raw_;
  return LevelChange{burst_start_ns_, stable_};
}

}  // namespace accelcal::gpio
