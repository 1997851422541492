// The sensor as the event loop sees it: the bus (/dev/i2c-N, or the simulated chip), the
// Mpu6050 driver stepped from a timerfd (or from a data-ready line, SensorTrigger), and the
// sensor's health as the driver's state machine shows it. Delivers each sample with its
// CLOCK_MONOTONIC time; never throws or logs on the sample path.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "daemon/config.hpp"
#include "daemon/event_loop.hpp"
#include "daemon/loop_sources.hpp"
#include "daemon/sim_sensor.hpp"
#include "sensor/i2c_bus.hpp"
#include "sensor/mpu6050.hpp"
#include "sensor/raw_sample.hpp"

namespace accelcal::daemon {

// The sensor's timing, for a data-ready line (daemon/gpio): with an external trigger the
// daemon polls the driver on each data_ready() instead of on its timer (a slow safety timer
// stays, so a missed edge only delays, never stops, the stream).
class SensorTrigger {
 public:
  virtual ~SensorTrigger() = default;
  virtual void use_external_trigger(bool enabled) = 0;
  // An edge at `edge_t_ns` (CLOCK_MONOTONIC, e.g. the kernel's line-event time stamp).
  virtual void data_ready(std::int64_t edge_t_ns) = 0;
};

enum class SensorHealth { kStarting, kOk, kLost };
const char* to_string(SensorHealth h);  // "starting", "ok", "lost"

class SensorInput final : public SensorTrigger {
 public:
  // `t_mono_ns`: the sample's time on CLOCK_MONOTONIC (the chip time mapped back in sim mode).
  using SampleHandler = std::function<void(const sensor::RawSample&, std::int64_t t_mono_ns)>;
  using HealthHandler = std::function<void(SensorHealth, const std::string& message)>;

  // Opens the bus (throws accelcal::SystemError naming it) and starts the driver. A chip that
  // does not answer is not an error here: the sensor is then "lost" and retried by the driver.
  SensorInput(EventLoop& loop, const Config& config, SampleHandler on_sample,
              HealthHandler on_health);
  ~SensorInput() override;
  SensorInput(const SensorInput&) = delete;
  SensorInput& operator=(const SensorInput&) = delete;

  SensorHealth health() const { return health_; }
  const sensor::Mpu6050Counters& counters() const { return driver_->counters(); }
  double rate_hz() const { return driver_->sample_rate_hz(); }
  SimulatedSensor* simulated() { return sim_.get(); }
  SensorIdentity identity() const;
  std::string describe() const;

  // SensorTrigger
  void use_external_trigger(bool enabled) override;
  void data_ready(std::int64_t edge_t_ns) override;

 private:
  void poll();
  void schedule();
  std::int64_t driver_now_ns() const;
  void set_health(SensorHealth h, const std::string& message);

  EventLoop& loop_;
  SensorConfig config_;
  SampleHandler on_sample_;
  HealthHandler on_health_;
  std::unique_ptr<SimulatedSensor> sim_;
  std::unique_ptr<sensor::I2cBus> bus_;  // when not simulated
  std::unique_ptr<sensor::Mpu6050> driver_;
  std::vector<sensor::RawSample> batch_;
  TimerFd timer_;
  bool external_trigger_ = false;
  SensorHealth health_ = SensorHealth::kStarting;
  std::int64_t started_ns_ = 0;
  std::uint8_t who_am_i_ = 0;
};

}  // namespace accelcal::daemon
