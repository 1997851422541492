// What waits for the broker: a bounded queue that never drops state and drops the oldest
// samples first. Retained messages (status, calibration, health, ...) replace a queued one of
// the same topic (the broker keeps only the latest anyway); events queue in order; sample
// messages queue up to a limit, beyond which the oldest go and are counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

namespace accelcal::mqtt {

struct OutMessage {
  std::string topic;
  std::string payload;
  int qos = 1;
  bool retain = false;
  std::size_t samples = 0;  // samples carried (sample messages), for the drop count
};

struct QueueCounters {
  std::uint64_t sample_messages_dropped = 0;
  std::uint64_t samples_dropped = 0;
  std::uint64_t events_dropped = 0;  // only past max_events, which a live broker never reaches
  std::uint64_t retained_replaced = 0;
};

class PublishQueue {
 public:
  PublishQueue(std::size_t max_sample_messages, std::size_t max_events = 10000)
      : max_samples_(max_sample_messages), max_events_(max_events) {}

  void push_retained(OutMessage message);  // replaces a queued message of the same topic
  void push_event(OutMessage message);
  void push_samples(OutMessage message);  // drops the oldest sample message when full
  // Puts a message that was sent on a connection that broke back at the front of its queue
  // (call in reverse order of sending). A retained one is skipped when a newer message of its
  // topic is queued.
  void requeue(OutMessage message);

  bool empty() const { return state_.empty() && samples_.empty(); }
  // The message to send next (state and events first), without taking it; nullptr if none.
  const OutMessage* front() const;
  void pop_front();

  std::size_t sample_messages() const { return samples_.size(); }
  std::size_t state_messages() const { return state_.size(); }
  const QueueCounters& counters() const { return counters_; }

 private:
  std::size_t max_samples_;
  std::size_t max_events_;
  std::deque<OutMessage> state_;  // retained and events, in order
  std::deque<OutMessage> samples_;
  QueueCounters counters_;
};

}  // namespace accelcal::mqtt
