#include "publish_queue.hpp"

#include <algorithm>

namespace accelcal::mqtt {

void PublishQueue::push_retained(OutMessage message) {
  message.retain = true;
  auto same = std::find_if(state_.begin(), state_.end(), [&](const OutMessage& m) {
    return m.retain && m.topic == message.topic;
  });
  if (same != state_.end()) {
    *same = std::move(message);
    ++counters_.retained_replaced;
    return;
  }
  state_.push_back(std::move(message));
}

void PublishQueue::push_event(OutMessage message) {
  const auto events = static_cast<std::size_t>(
      std::count_if(state_.begin(), state_.end(), [](const OutMessage& m) { return !m.retain; }));
  if (events >= max_events_) {
    auto oldest =
        std::find_if(state_.begin(), state_.end(), [](const OutMessage& m) { return !m.retain; });
    state_.erase(oldest);
    ++counters_.events_dropped;
  }
  state_.push_back(std::move(message));
}

void PublishQueue::push_samples(OutMessage message) {
  while (samples_.size() >= max_samples_ && !samples_.empty()) {
    ++counters_.sample_messages_dropped;
    counters_.samples_dropped += samples_.front().samples;
    samples_.pop_front();
  }
  samples_.push_back(std::move(message));
}

void PublishQueue::requeue(OutMessage message) {
  if (message.samples > 0) {
    samples_.push_front(std::move(message));
    return;
  }
  if (message.retain && std::any_of(state_.begin(), state_.end(), [&](const OutMessage& m) {
        return m.retain && m.topic == message.topic;
      }))
    return;
  state_.push_front(std::move(message));
}

const OutMessage* PublishQueue::front() const {
  if (!state_.empty())
    return &state_.front();
  if (!samples_.empty())
    return &samples_.front();
  return nullptr;
}

void PublishQueue::pop_front() {
  if (!state_.empty())
    state_.pop_front();
  else if (!samples_.empty())
    samples_.pop_front();
}

}  // namespace accelcal::mqtt
