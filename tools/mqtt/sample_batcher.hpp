// Turns the daemon's sample stream into a bounded number of MQTT messages: "batch" keeps every
// sample (one message per period, or earlier when max_batch samples are in), "mean" sends one
// summary per period. Payloads are in docs/mqtt.md.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "protocol/messages.hpp"

namespace accelcal::mqtt {

enum class BatchMode { kBatch, kMean };

struct BatchMessage {
  std::string payload;
  std::size_t samples = 0;
};

// Tilt of the acceleration vector: from +Z (tilt), about X (roll) and about Y (pitch), degrees.
struct Tilt {
  double tilt_deg = 0.0;
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
};
Tilt tilt_of(const protocol::Vector3& acc);

class SampleBatcher {
 public:
  SampleBatcher(BatchMode mode, std::size_t max_batch);

  // Adds one sample; in batch mode returns the message once max_batch samples are in.
  std::optional<BatchMessage> add(const protocol::Sample& sample);
  // The message of the period that just ended; nullopt when no sample came in it.
  std::optional<BatchMessage> flush();
  std::size_t pending() const { return count_; }

 private:
  BatchMessage make_batch();
  BatchMessage make_mean();
  void reset();

  BatchMode mode_;
  std::size_t max_batch_;
  std::size_t count_ = 0;
  std::vector<protocol::Sample> batch_;  // batch mode
  // mean mode: running sums and extremes
  protocol::Sample first_, last_;
  protocol::Vector3 sum_{}, min_{}, max_{};
  bool calibrated_ = true;
  // Both modes: the gyro's corrected rate (rad/s), summed over the samples that carry one.
  protocol::Vector3 gyro_sum_{};
  std::size_t gyro_count_ = 0;
};

}  // namespace accelcal::mqtt
