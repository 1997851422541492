// The MPU6050 driver: a state machine in the manner of PX4's InvenSense drivers,
//   RESET -> WAIT_FOR_RESET -> CONFIGURE -> READ,
// stepped by poll() from the caller's event loop (no threads, no sleeping, no allocation but
// the caller's vector). In READ it drains the FIFO (or reads one sample in register mode),
// re-checks one configuration register every ~100 ms, and falls back to RESET on a changed
// register, too many failed transfers, no data, or stuck data. The sample path never throws
// and never logs: poll() returns a status and counts in Mpu6050Counters.
//
// Typical use from an epoll loop (timerfd armed at next_poll_ns()):
//   sensor::Mpu6050 imu(bus, {.rate_hz = 1000, .accel_range_g = 2});
//   imu.probe();                              // set-up: throws Error naming bus/address/register
//   std::vector<sensor::RawSample> batch;     // reserve once (imu.max_samples_per_poll())
//   on timer: batch.clear(); imu.poll(batch, now_ns); consume(batch); rearm(imu.next_poll_ns());
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sensor/i2c_bus.hpp"
#include "sensor/mpu6050_registers.hpp"
#include "sensor/raw_sample.hpp"

namespace accelcal::sensor {

struct Mpu6050Config {
  // The output data rates the driver accepts (1 kHz / (1 + SMPLRT_DIV), SMPLRT_DIV 0..249):
  // the daemon's configuration reader checks [sensor] rate_hz against these, the one source.
  static constexpr int kMinRateHz = 4;
  static constexpr int kMaxRateHz = 1000;
  std::uint8_t address = mpu6050::kAddressAd0Low;
  int rate_hz = 100;         // 4..1000; realised as 1 kHz / (1 + SMPLRT_DIV), see sample_rate_hz()
  int accel_range_g = 2;     // 2, 4, 8, 16
  int gyro_range_dps = 250;  // 250, 500, 1000, 2000
  std::optional<int> dlpf_cfg{};  // CONFIG.DLPF_CFG 1..6; default: the widest band below rate/2
  bool use_fifo = true;    // false: register mode, one 15-byte read from INT_STATUS per sample
  bool fifo_gyro = false;  // FIFO frames with gyro (14 bytes) instead of accel + temp (8 bytes)
  // Register mode: take a sample only when INT_STATUS.DATA_RDY_INT is set (polled twice per
  // period). false reads the data registers once per period and takes each read as a sample
  // (for a register file that has no data-ready logic, e.g. i2c-stub).
  bool require_data_ready = true;
  std::int64_t poll_interval_ns = 0;  // 0: chosen from the rate (see poll_interval_ns())
  std::int64_t register_check_interval_ns = 100'000'000;  // one table row per interval; 0 off
  std::int64_t data_timeout_ns = 250'000'000;   // no new sample for this long -> reset; 0 off
  std::int64_t stuck_timeout_ns = 500'000'000;  // identical accel counts this long -> reset; 0 off
  int max_consecutive_failures = 10;            // failed transfers in a row -> reset
};

enum class DriverState { kReset, kWaitForReset, kConfigure, kRead };
const char* to_string(DriverState s);

enum class PollStatus {
  kSamples,     // one or more samples appended
  kNoData,      // streaming, nothing new yet
  kStarting,    // in RESET / WAIT_FOR_RESET / CONFIGURE: not streaming yet
  kBusError,    // a transfer failed (counted); retried on the next poll
  kOverflow,    // the FIFO overflowed: samples lost (counted), FIFO reset
  kRecovering,  // the chip is being reset (changed register, failures, no data, stuck data)
};
const char* to_string(PollStatus s);

struct Mpu6050Counters {
  std::uint64_t samples = 0;  // delivered
  std::uint64_t polls = 0;
  std::uint64_t bad_transfers = 0;  // every failed transfer, any state
  std::uint64_t fifo_overflows = 0;
  std::uint64_t fifo_resets = 0;          // overflows, aborted FIFO reads and (re)starts
  std::uint64_t resets = 0;               // DEVICE_RESETs written (the first start included)
  std::uint64_t register_mismatches = 0;  // the re-check found a register changed
  std::uint64_t dropped_samples = 0;      // known lost (overflow, missed data-ready)
  std::uint64_t data_timeouts = 0;
  std::uint64_t stuck_data = 0;          // resets because the data stopped changing
  std::uint64_t wrong_who_am_i = 0;      // WAIT_FOR_RESET saw another WHO_AM_I
  std::uint64_t reset_bit_stuck = 0;     // DEVICE_RESET never cleared (register file w/o logic)
  std::uint64_t configure_failures = 0;  // a read-back differed after configuring
  std::uint64_t repeated_reads = 0;      // register mode: the same data again, not a sample
};

// Every counter with its field name ("bad_transfers", ...), in declaration order: what the
// daemon's STATUS reports as "driver" (docs/protocol.md), so none is left out.
struct NamedCounter {
  const char* name;
  std::uint64_t value;
};
inline constexpr std::size_t kMpu6050CounterCount = 14;
std::array<NamedCounter, kMpu6050CounterCount> named_counters(const Mpu6050Counters& c);

// One row of the configuration table: after configuring, (value & (set | clear)) == set.
struct RegisterSetting {
  std::uint8_t reg = 0;
  std::uint8_t set_bits = 0;
  std::uint8_t clear_bits = 0;
  bool matches(std::uint8_t value) const { return (value & (set_bits | clear_bits)) == set_bits; }
};

class Mpu6050 {
 public:
  static constexpr std::int64_t kResetWaitNs = 100'000'000;  // datasheet: 100 ms after reset
  static constexpr std::int64_t kResetTimeoutNs = 1'000'000'000;
  static constexpr std::int64_t kRetryIntervalNs = 100'000'000;  // RESET retries when nothing acks

  // Validates the configuration (throws accelcal::Error naming the field); no I/O. `bus` must
  // outlive the driver.
  Mpu6050(I2cBus& bus, const Mpu6050Config& config);
  Mpu6050(Mpu6050&&) noexcept = default;
  Mpu6050& operator=(Mpu6050&&) noexcept = default;
  Mpu6050(const Mpu6050&) = delete;
  Mpu6050& operator=(const Mpu6050&) = delete;

  // Set-up check: reads WHO_AM_I and returns it when it is an MPU6050's. Throws
  // accelcal::SystemError naming bus, address and register when nothing answers, or
  // accelcal::Error naming the part that answered instead (MPU-6500, MPU-9250, ICM-20xxx...).
  std::uint8_t probe();

  // One step of the state machine at `now_ns` (CLOCK_MONOTONIC, or the clock the bus lives in).
  // Appends samples to `out` (never clears it). Never throws (except std::bad_alloc from `out`)
  // and never logs.
  PollStatus poll(std::vector<RawSample>& out, std::int64_t now_ns);
  // When poll() wants to be called next (absolute, same clock).
  std::int64_t next_poll_ns() const { return next_poll_ns_; }

  DriverState state() const { return state_; }
  bool streaming() const { return state_ == DriverState::kRead; }
  const Mpu6050Counters& counters() const { return counters_; }
  // The last failure in words (bus, address, register, errno explained); empty if none. For
  // status messages, not the sample path.
  std::string last_failure() const;
  int last_errno() const { return last_errno_; }

  const Mpu6050Config& config() const { return config_; }
  std::uint8_t smplrt_div() const { return smplrt_div_; }
  int dlpf_cfg() const { return dlpf_cfg_; }
  double sample_rate_hz() const;
  std::int64_t sample_period_ns() const { return period_ns_; }
  std::int64_t poll_interval_ns() const { return poll_interval_ns_; }
  double accel_counts_per_g() const;
  std::size_t fifo_frame_bytes() const { return frame_bytes_; }
  // Upper bound of samples one poll() can append (a full FIFO): reserve this much.
  std::size_t max_samples_per_poll() const;
  std::span<const RegisterSetting> register_table() const { return table_; }

 private:
  void enter(DriverState s, std::int64_t now_ns);
  PollStatus step_reset(std::int64_t now_ns);
  PollStatus step_wait_for_reset(std::int64_t now_ns);
  PollStatus step_configure(std::int64_t now_ns);
  PollStatus step_read(std::vector<RawSample>& out, std::int64_t now_ns);
  PollStatus read_fifo(std::vector<RawSample>& out, std::int64_t now_ns);
  PollStatus read_registers(std::vector<RawSample>& out, std::int64_t now_ns);
  bool check_next_register();
  bool reset_fifo();
  void lose_samples_since_last(std::int64_t now_ns);
  void emit(std::vector<RawSample>& out, const std::uint8_t* frame, std::int64_t estimate_ns);
  std::int64_t timestamp(std::int64_t estimate_ns) const;
  PollStatus transfer_failed(std::int64_t now_ns);
  int record(int err, std::uint8_t reg, const char* action);
  int read_byte(std::uint8_t reg, std::uint8_t& value);
  int write_byte(std::uint8_t reg, std::uint8_t value);
  int read_block(std::uint8_t reg, std::span<std::uint8_t> out);

  I2cBus* bus_;
  Mpu6050Config config_;
  std::vector<RegisterSetting> table_;
  std::uint8_t smplrt_div_ = 0;
  int dlpf_cfg_ = 1;
  std::uint8_t accel_fs_sel_ = 0;
  std::int64_t period_ns_ = 0;
  std::int64_t poll_interval_ns_ = 0;
  std::size_t frame_bytes_ = 0;

  DriverState state_ = DriverState::kReset;
  std::int64_t state_since_ns_ = 0;
  std::int64_t next_poll_ns_ = 0;
  std::int64_t next_check_ns_ = 0;
  std::size_t check_row_ = 0;
  int consecutive_failures_ = 0;
  int configure_attempts_ = 0;
  std::uint64_t next_seq_ = 0;
  std::optional<std::int64_t> last_sample_ns_;  // in this run (since the last CONFIGURE)
  std::int64_t last_data_ns_ = 0;               // last new sample, or entry into READ
  std::int64_t last_estimate_ns_ = 0;           // register mode: unfiltered time of the last sample
  std::int64_t last_change_ns_ = 0;             // last time the accel counts changed
  std::array<std::int16_t, 3> last_accel_{};
  std::uint8_t last_who_am_i_ = 0;
  std::array<std::uint8_t, sizeof(mpu6050::SensorDataBurst)> last_data_{};  // register mode
  bool have_last_data_ = false;

  Mpu6050Counters counters_;
  int last_errno_ = 0;
  std::uint8_t last_reg_ = 0;
  const char* last_action_ = "";
};

}  // namespace accelcal::sensor
