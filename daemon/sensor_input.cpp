#include "daemon/sensor_input.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <map>

#include "accelcal/error.hpp"
#include "sensor/clock.hpp"
#include "sensor/linux_i2c_bus.hpp"

namespace accelcal::daemon {

namespace {

// A chip that has not streamed this long after start is reported lost.
constexpr std::int64_t kStartGraceNs = 2'000'000'000;
// With a data-ready line the timer only guards against missed edges.
constexpr std::int64_t kSafetyPollNs = 100'000'000;

sensor::Mpu6050Config driver_config(const SensorConfig& c, double time_scale) {
  sensor::Mpu6050Config d;
  // The driver's timeouts are in chip time; a sped-up simulation must not turn a short stall
  // of the loop (a busy machine) into a "no data" reset.
  d.data_timeout_ns =
      static_cast<std::int64_t>(static_cast<double>(d.data_timeout_ns) * time_scale);
  d.stuck_timeout_ns =
      static_cast<std::int64_t>(static_cast<double>(d.stuck_timeout_ns) * time_scale);
  d.address = static_cast<std::uint8_t>(c.address);
  d.rate_hz = static_cast<int>(c.rate_hz);
  d.accel_range_g = c.range_g;
  static const std::map<int, int> kDlpfCfg{{184, 1}, {94, 2}, {44, 3}, {21, 4}, {10, 5}, {5, 6}};
  if (c.dlpf_hz != 0)
    d.dlpf_cfg = kDlpfCfg.at(c.dlpf_hz);
  d.use_fifo = c.fifo;
  d.fifo_gyro = c.gyro;
  d.gyro_range_dps = c.gyro_range_dps;
  if (c.poll_hz > 0.0)
    d.poll_interval_ns = static_cast<std::int64_t>(1e9 / c.poll_hz);
  return d;
}

}  // namespace

const char* to_string(SensorHealth h) {
  switch (h) {
    case SensorHealth::kStarting:
      return "starting";
    case SensorHealth::kOk:
      return "ok";
    case SensorHealth::kLost:
      return "lost";
  }
  return "?";
}

SensorInput::SensorInput(EventLoop& loop, const Config& config, SampleHandler on_sample,
                         HealthHandler on_health)
    : loop_(loop),
      config_(config.sensor),
      on_sample_(std::move(on_sample)),
      on_health_(std::move(on_health)) {
  sensor::I2cBus* bus = nullptr;
  if (config_.kind == "sim") {
    sim_ = std::make_unique<SimulatedSensor>(config.sim);
    bus = &sim_->chip();
  } else {
    bus_ = std::make_unique<sensor::LinuxI2cBus>(config_.bus);
    bus = bus_.get();
  }
  driver_ = std::make_unique<sensor::Mpu6050>(
      *bus, driver_config(config_, config_.kind == "sim" ? config.sim.time_scale : 1.0));
  batch_.reserve(driver_->max_samples_per_poll());
  try {
    who_am_i_ = driver_->probe();
  } catch (const Error& e) {
    // Not fatal: the driver keeps trying, and the status says why nothing streams.
    spdlog::warn("sensor: {}", e.what());
  }
  started_ns_ = sensor::monotonic_now_ns();
  loop_.add_fd(
      timer_.fd(), EPOLLIN,
      [this](std::uint32_t) {
        timer_.consume();
        poll();
      },
      "sensor timer");
  timer_.arm_at(started_ns_);
}

SensorInput::~SensorInput() {
  loop_.remove_fd(timer_.fd());
}

std::int64_t SensorInput::driver_now_ns() const {
  return sim_ ? sim_->now_ns() : sensor::monotonic_now_ns();
}

void SensorInput::poll() {
  if (sim_)
    sim_->tick();
  batch_.clear();
  const std::int64_t now = driver_now_ns();
  driver_->poll(batch_, now);
  for (const sensor::RawSample& s : batch_)
    on_sample_(s, sim_ ? sim_->to_monotonic(s.t_ns) : s.t_ns);
  // Health follows the driver's state machine (reporting is off the per-sample path: only on
  // a change).
  if (driver_->streaming()) {
    if (health_ != SensorHealth::kOk && !batch_.empty())
      set_health(SensorHealth::kOk, fmt::format("streaming at {:.0f} Hz", rate_hz()));
  } else if (health_ == SensorHealth::kOk ||
             (health_ == SensorHealth::kStarting &&
              sensor::monotonic_now_ns() - started_ns_ > kStartGraceNs)) {
    const std::string why = driver_->last_failure();
    set_health(SensorHealth::kLost,
               why.empty() ? std::string("the sensor stopped answering") : why);
  }
  schedule();
}

void SensorInput::schedule() {
  std::int64_t next = driver_->next_poll_ns();
  if (external_trigger_ && driver_->streaming()) {
    next += kSafetyPollNs;
    timer_.arm_at(sim_ ? sim_->to_monotonic(next) : next);
    return;
  }
  // While streaming the driver polls on a fixed grid: a periodic timer then needs no re-arming.
  // (In other states, or when the grid restarts, the next time is off the grid and re-arms.)
  const std::int64_t at = sim_ ? sim_->to_monotonic(next) : next;
  const std::int64_t period = sim_ ? sim_->to_monotonic(next + driver_->poll_interval_ns()) - at
                                   : driver_->poll_interval_ns();
  timer_.arm_on_grid(at, driver_->streaming() ? period : 0);
}

void SensorInput::set_health(SensorHealth h, const std::string& message) {
  health_ = h;
  on_health_(h, message);
}

void SensorInput::use_external_trigger(bool enabled) {
  external_trigger_ = enabled;
  schedule();
}

void SensorInput::data_ready(std::int64_t /*edge_t_ns*/) {
  // The driver stamps samples with its poll time; polling right at the edge makes that the
  // edge time to within the wake-up latency.
  poll();
}

SensorIdentity SensorInput::identity() const {
  SensorIdentity id;
  id.kind = config_.kind;
  id.bus = sim_ ? std::string("sim") : config_.bus;
  id.address = config_.address;
  id.who_am_i = who_am_i_ != 0 ? who_am_i_ : -1;
  id.range_g = config_.range_g;
  return id;
}

std::string SensorInput::describe() const {
  if (sim_)
    return sim_->describe();
  return fmt::format("MPU6050 at {} address 0x{:02x}", config_.bus, config_.address);
}

}  // namespace accelcal::daemon
