// A simulated MPU6050 at the register level, behind the I2cBus interface, so the real driver
// runs unchanged against it: power-on/reset defaults (asleep), WHO_AM_I, SMPLRT_DIV/CONFIG
// sample rate, ACCEL_CONFIG/GYRO_CONFIG ranges, data registers, the 1024-byte FIFO (FIFO_EN
// contents in register order, overflow overwriting the oldest bytes and raising FIFO_OFLOW_INT),
// INT_STATUS cleared on read, self-clearing reset bits, and NACKs while DEVICE_RESET runs.
//
// Time comes from an injected clock (CLOCK_MONOTONIC in the daemon, a VirtualClock in tests):
// on every transfer the chip first produces the samples due since the last one, each from the
// physics source at its own sample time. Fault injection covers what a real bus does: NACK/EIO
// bursts, disconnect and reconnect, a spontaneous reset (brown-out), stuck data.
#pragma once

#include <array>
#include <cerrno>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "sensor/clock.hpp"
#include "sensor/i2c_bus.hpp"
#include "sensor/mpu6050_registers.hpp"

namespace accelcal::sensor {

// What an ideal-interface chip would output at one instant: the reading in g (true error, noise
// and temperature effects already applied by the physics), rate and die temperature. The chip
// only scales to its configured range, rounds and saturates.
struct PhysicsSample {
  std::array<double, 3> accel_g{0.0, 0.0, 1.0};
  std::array<double, 3> gyro_dps{0.0, 0.0, 0.0};
  double temp_c = 25.0;
};
using PhysicsSource = std::function<PhysicsSample(std::int64_t t_ns)>;

// A sensor lying still, face up: (0, 0, 1) g at 25 degrees C (no noise).
PhysicsSource still_physics(std::array<double, 3> accel_g = {0.0, 0.0, 1.0}, double temp_c = 25.0);

struct SimChipOptions {
  std::string bus_name = "sim";
  std::uint8_t address = mpu6050::kAddressAd0Low;
  std::uint8_t who_am_i = mpu6050::kWhoAmIValue;  // another value plays another part
  std::int64_t reset_duration_ns = 5'000'000;     // NACKs for this long after DEVICE_RESET
};

struct SimChipStats {
  std::uint64_t transfers = 0;
  std::uint64_t failed_transfers = 0;  // injected faults, NACKs while resetting or disconnected
  std::uint64_t samples_generated = 0;
  std::uint64_t fifo_overflows = 0;  // samples that overwrote unread FIFO bytes
  std::uint64_t device_resets = 0;   // DEVICE_RESET writes and spontaneous resets
};

class SimChip final : public I2cBus {
 public:
  SimChip(ClockSource clock, PhysicsSource physics, SimChipOptions options = {});
  SimChip(SimChip&&) noexcept = default;
  SimChip& operator=(SimChip&&) noexcept = default;

  // I2cBus. Any address but options.address gives ENXIO, as an empty bus does.
  const std::string& name() const override { return options_.bus_name; }
  [[nodiscard]] int probe(std::uint8_t address) noexcept override;
  [[nodiscard]] int read_byte(std::uint8_t address, std::uint8_t reg,
                              std::uint8_t& value) noexcept override;
  [[nodiscard]] int write_byte(std::uint8_t address, std::uint8_t reg,
                               std::uint8_t value) noexcept override;
  [[nodiscard]] int read_block(std::uint8_t address, std::uint8_t reg,
                               std::span<std::uint8_t> out) noexcept override;

  // Fault injection.
  // The next `count` transfers fail with `errnum` (EREMOTEIO/ENXIO: NACK; EIO; ETIMEDOUT).
  void fail_next_transfers(int count, int errnum = EREMOTEIO);
  // Unplugged: every transfer NACKs (ENXIO) and the chip stops sampling.
  void disconnect();
  // Plugged back in; with power_cycled the chip comes back at its power-on defaults (asleep).
  void reconnect(bool power_cycled = true);
  // A brown-out: every register back to its reset value, FIFO emptied, no NACK window.
  void spontaneous_reset();
  // Stuck data: the data registers and FIFO repeat the last sample until cleared or a
  // DEVICE_RESET (a latched-up signal chain that a reset cures).
  void set_stuck(bool stuck);
  void set_who_am_i(std::uint8_t who_am_i);
  void set_physics(PhysicsSource physics);

  // Inspection (no side effects, no faults, no sampling): for tests.
  std::uint8_t peek(std::uint8_t reg) const;
  // A register changed behind the driver's back (a glitch), without the write's side effects.
  void poke(std::uint8_t reg, std::uint8_t value);
  std::size_t fifo_bytes() const { return fifo_size_; }
  bool connected() const { return connected_; }
  bool sleeping() const;
  std::int64_t sample_period_ns() const;
  const SimChipStats& stats() const { return stats_; }
  const SimChipOptions& options() const { return options_; }

 private:
  int begin_transfer(std::uint8_t address) noexcept;  // faults and time; 0 to go on
  void advance(std::int64_t now_ns) noexcept;
  void produce(std::int64_t t_ns) noexcept;
  void restart_sampling(std::int64_t now_ns) noexcept;
  void load_defaults() noexcept;
  std::uint8_t read_register(std::uint8_t reg) noexcept;  // with read side effects
  void write_register(std::uint8_t reg, std::uint8_t value, std::int64_t now_ns) noexcept;
  bool fifo_push(std::uint8_t byte) noexcept;  // true when it overwrote the oldest byte
  bool running(std::int64_t now_ns) const noexcept;

  ClockSource clock_;
  PhysicsSource physics_;
  SimChipOptions options_;
  std::array<std::uint8_t, mpu6050::kRegisterCount> regs_{};
  std::array<std::uint8_t, mpu6050::kFifoSizeBytes> fifo_{};
  std::size_t fifo_head_ = 0;  // oldest byte
  std::size_t fifo_size_ = 0;
  std::uint8_t fifo_last_read_ = 0;
  std::optional<std::int64_t> next_sample_ns_;
  std::optional<std::int64_t> resetting_until_ns_;
  bool connected_ = true;
  bool stuck_ = false;
  std::optional<PhysicsSample> stuck_sample_;
  PhysicsSample last_sample_;
  int fail_remaining_ = 0;
  int fail_errnum_ = EREMOTEIO;
  SimChipStats stats_;
};

}  // namespace accelcal::sensor
