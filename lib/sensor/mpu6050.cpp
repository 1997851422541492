#include "sensor/mpu6050.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>

#include "accelcal/error.hpp"
#include "sensor/i2c_errors.hpp"
#include "sensor/invensense_parts.hpp"
#include "sensor/register_names.hpp"

namespace accelcal::sensor {

static_assert(sizeof(Mpu6050Counters) == kMpu6050CounterCount * sizeof(std::uint64_t),
              "a counter was added to Mpu6050Counters: name it in named_counters()");

std::array<NamedCounter, kMpu6050CounterCount> named_counters(const Mpu6050Counters& c) {
  return {{{"samples", c.samples},
           {"polls", c.polls},
           {"bad_transfers", c.bad_transfers},
           {"fifo_overflows", c.fifo_overflows},
           {"fifo_resets", c.fifo_resets},
           {"resets", c.resets},
           {"register_mismatches", c.register_mismatches},
           {"dropped_samples", c.dropped_samples},
           {"data_timeouts", c.data_timeouts},
           {"stuck_data", c.stuck_data},
           {"wrong_who_am_i", c.wrong_who_am_i},
           {"reset_bit_stuck", c.reset_bit_stuck},
           {"configure_failures", c.configure_failures},
           {"repeated_reads", c.repeated_reads}}};
}

namespace mr = mpu6050;

const char* to_string(DriverState s) {
  switch (s) {
    case DriverState::kReset:
      return "RESET";
    case DriverState::kWaitForReset:
      return "WAIT_FOR_RESET";
    case DriverState::kConfigure:
      return "CONFIGURE";
    case DriverState::kRead:
      return "READ";
  }
  return "?";
}

const char* to_string(PollStatus s) {
  switch (s) {
    case PollStatus::kSamples:
      return "samples";
    case PollStatus::kNoData:
      return "no data";
    case PollStatus::kStarting:
      return "starting";
    case PollStatus::kBusError:
      return "bus error";
    case PollStatus::kOverflow:
      return "FIFO overflow";
    case PollStatus::kRecovering:
      return "recovering";
  }
  return "?";
}

namespace {

constexpr std::int64_t kConfigureRetryNs = 10'000'000;
constexpr std::int64_t kWaitPollNs = 10'000'000;
constexpr int kMaxConfigureAttempts = 3;

std::size_t index_of(std::span<const int> values, int v) {
  auto it = std::find(values.begin(), values.end(), v);
  return static_cast<std::size_t>(it - values.begin());
}

// The widest DLPF band (DLPF_CFG 1..6: 184, 94, 44, 21, 10, 5 Hz) below half the sample rate.
int default_dlpf(double rate_hz) {
  constexpr std::array<double, 6> kBandHz{184, 94, 44, 21, 10, 5};
  for (std::size_t i = 0; i < kBandHz.size(); ++i) {
    if (kBandHz[i] <= rate_hz / 2)
      return static_cast<int>(i) + 1;
  }
  return 6;
}

std::int16_t be16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] << 8 | p[1]));
}

}  // namespace

Mpu6050::Mpu6050(I2cBus& bus, const Mpu6050Config& config) : bus_(&bus), config_(config) {
  const std::string where =
      fmt::format("MPU6050 on {} address 0x{:02x}", bus.name(), config.address);
  if (config.address > 0x77)
    throw Error(where, "address must be a 7-bit I2C address (0x68 or 0x69 for an MPU6050)");
  const std::size_t fs = index_of(mr::kAccelRangesG, config.accel_range_g);
  if (fs >= mr::kAccelRangesG.size())
    throw Error(where,
                fmt::format("accel range {} g: must be 2, 4, 8 or 16", config.accel_range_g));
  const std::size_t gfs = index_of(mr::kGyroRangesDps, config.gyro_range_dps);
  if (gfs >= mr::kGyroRangesDps.size())
    throw Error(where, fmt::format("gyro range {} deg/s: must be 250, 500, 1000 or 2000",
                                   config.gyro_range_dps));
  if (config.rate_hz < Mpu6050Config::kMinRateHz || config.rate_hz > Mpu6050Config::kMaxRateHz)
    throw Error(where,
                fmt::format("rate {} Hz: must be {}..{} Hz (1 kHz / (1 + SMPLRT_DIV))",
                            config.rate_hz, Mpu6050Config::kMinRateHz, Mpu6050Config::kMaxRateHz));
  if (config.dlpf_cfg && (*config.dlpf_cfg < 1 || *config.dlpf_cfg > 6))
    throw Error(where, fmt::format("DLPF_CFG {}: must be 1..6 (0 and 7 switch the gyro to 8 kHz, "
                                   "which the accelerometer cannot follow)",
                                   *config.dlpf_cfg));
  if (config.max_consecutive_failures < 1)
    throw Error(where, "max_consecutive_failures must be at least 1");

  const int base = mr::kGyroOutputRateDlpfOnHz;
  const int div = std::clamp((base + config.rate_hz / 2) / config.rate_hz - 1, 0, 255);
  smplrt_div_ = static_cast<std::uint8_t>(div);
  period_ns_ = static_cast<std::int64_t>(1 + div) * 1'000'000'000 / base;
  dlpf_cfg_ = config.dlpf_cfg.value_or(default_dlpf(sample_rate_hz()));
  accel_fs_sel_ = static_cast<std::uint8_t>(fs);
  frame_bytes_ =
      config.fifo_gyro ? sizeof(mr::FifoFrameAccelTempGyro) : sizeof(mr::FifoFrameAccelTemp);

  if (config.poll_interval_ns > 0) {
    poll_interval_ns_ = config.poll_interval_ns;
  } else if (config.use_fifo) {
    // A quarter of the time the FIFO takes to fill, at most 20 ms: room for a late poll.
    const std::int64_t fill_ns =
        static_cast<std::int64_t>(mr::kFifoSizeBytes / frame_bytes_) * period_ns_;
    poll_interval_ns_ = std::clamp<std::int64_t>(fill_ns / 4, period_ns_, 20'000'000);
  } else if (config.require_data_ready) {
    // Twice per period: a sample is lost only if a wake-up is more than half a period late.
    poll_interval_ns_ = period_ns_ / 2;
  } else {
    poll_interval_ns_ = period_ns_;  // every poll is a sample: poll at the rate
  }

  namespace p1 = mr::pwr_mgmt_1;
  const auto fs_bits = static_cast<std::uint8_t>(fs << mr::accel_config::AFS_SEL_SHIFT);
  const auto gfs_bits = static_cast<std::uint8_t>(gfs << mr::gyro_config::FS_SEL_SHIFT);
  const auto dlpf = static_cast<std::uint8_t>(dlpf_cfg_);
  std::uint8_t fifo_bits = mr::fifo_en::ACCEL_FIFO_EN | mr::fifo_en::TEMP_FIFO_EN;
  if (config.fifo_gyro)
    fifo_bits |= mr::fifo_en::XG_FIFO_EN | mr::fifo_en::YG_FIFO_EN | mr::fifo_en::ZG_FIFO_EN;
  const std::uint8_t fifo_set = config.use_fifo ? fifo_bits : 0;
  const std::uint8_t user_set = config.use_fifo ? mr::user_ctrl::FIFO_EN : 0;
  const std::uint8_t int_set =
      config.use_fifo ? mr::int_enable::FIFO_OFLOW_EN : mr::int_enable::DATA_RDY_EN;
  table_ = {
      {mr::PWR_MGMT_1, p1::CLKSEL_PLL_XGYRO,
       static_cast<std::uint8_t>(p1::DEVICE_RESET | p1::SLEEP | p1::CYCLE | p1::TEMP_DIS |
                                 (p1::CLKSEL_MASK & ~p1::CLKSEL_PLL_XGYRO))},
      {mr::PWR_MGMT_2, 0, 0xFF},
      {mr::SMPLRT_DIV, smplrt_div_, static_cast<std::uint8_t>(~smplrt_div_)},
      {mr::CONFIG, dlpf,
       static_cast<std::uint8_t>(mr::config::EXT_SYNC_SET_MASK |
                                 (mr::config::DLPF_CFG_MASK & ~dlpf))},
      {mr::GYRO_CONFIG, gfs_bits,
       static_cast<std::uint8_t>((mr::gyro_config::FS_SEL_MASK & ~gfs_bits) |
                                 mr::gyro_config::XG_ST | mr::gyro_config::YG_ST |
                                 mr::gyro_config::ZG_ST)},
      {mr::ACCEL_CONFIG, fs_bits,
       static_cast<std::uint8_t>((mr::accel_config::AFS_SEL_MASK & ~fs_bits) |
                                 mr::accel_config::XA_ST | mr::accel_config::YA_ST |
                                 mr::accel_config::ZA_ST)},
      {mr::INT_ENABLE, int_set,
       static_cast<std::uint8_t>((mr::int_enable::FIFO_OFLOW_EN | mr::int_enable::I2C_MST_INT_EN |
                                  mr::int_enable::DATA_RDY_EN) &
                                 ~int_set)},
      {mr::FIFO_EN, fifo_set, static_cast<std::uint8_t>(~fifo_set)},
      {mr::USER_CTRL, user_set,
       static_cast<std::uint8_t>((mr::user_ctrl::FIFO_EN & ~user_set) | mr::user_ctrl::I2C_MST_EN |
                                 mr::user_ctrl::I2C_IF_DIS)},
  };
}

double Mpu6050::sample_rate_hz() const {
  return static_cast<double>(mr::kGyroOutputRateDlpfOnHz) / (1.0 + smplrt_div_);
}

double Mpu6050::accel_counts_per_g() const {
  return mr::kAccelCountsPerG[accel_fs_sel_];
}

std::size_t Mpu6050::max_samples_per_poll() const {
  return config_.use_fifo ? mr::kFifoSizeBytes / frame_bytes_ : 1;
}

std::uint8_t Mpu6050::probe() {
  std::uint8_t who = 0;
  if (int err = bus_->read_byte(config_.address, mr::WHO_AM_I, who))
    throw_transfer_error(bus_->name(), config_.address, mr::WHO_AM_I, "probing for an MPU6050",
                         err);
  if (who != mr::kWhoAmIValue) {
    throw Error(i2c_where(bus_->name(), config_.address, mr::WHO_AM_I, "WHO_AM_I"),
                fmt::format("expected an MPU6050 (0x{:02x}), found {}", mr::kWhoAmIValue,
                            describe_who_am_i(who)));
  }
  return who;
}

std::string Mpu6050::last_failure() const {
  if (counters_.wrong_who_am_i > 0 && last_errno_ == 0)
    return fmt::format("{}: {}", i2c_where(bus_->name(), config_.address, mr::WHO_AM_I, "WHO_AM_I"),
                       describe_who_am_i(last_who_am_i_));
  if (last_errno_ == 0)
    return {};
  return fmt::format(
      "{}: {}: {} ({})",
      i2c_where(bus_->name(), config_.address, last_reg_, mr::register_name(last_reg_)),
      last_action_, explain_transfer_errno(last_errno_, config_.address),
      std::error_code(last_errno_, std::generic_category()).message());
}

int Mpu6050::record(int err, std::uint8_t reg, const char* action) {
  if (err != 0) {
    ++counters_.bad_transfers;
    ++consecutive_failures_;
    last_errno_ = err;
    last_reg_ = reg;
    last_action_ = action;
  }
  return err;
}

int Mpu6050::read_byte(std::uint8_t reg, std::uint8_t& value) {
  return record(bus_->read_byte(config_.address, reg, value), reg, "read");
}
int Mpu6050::write_byte(std::uint8_t reg, std::uint8_t value) {
  return record(bus_->write_byte(config_.address, reg, value), reg, "write");
}
int Mpu6050::read_block(std::uint8_t reg, std::span<std::uint8_t> out) {
  return record(bus_->read_block(config_.address, reg, out), reg, "block read");
}

void Mpu6050::enter(DriverState s, std::int64_t now_ns) {
  state_ = s;
  state_since_ns_ = now_ns;
  next_poll_ns_ = now_ns;
}

PollStatus Mpu6050::poll(std::vector<RawSample>& out, std::int64_t now_ns) {
  ++counters_.polls;
  switch (state_) {
    case DriverState::kReset:
      return step_reset(now_ns);
    case DriverState::kWaitForReset:
      return step_wait_for_reset(now_ns);
    case DriverState::kConfigure:
      return step_configure(now_ns);
    case DriverState::kRead:
      return step_read(out, now_ns);
  }
  return PollStatus::kStarting;
}

PollStatus Mpu6050::step_reset(std::int64_t now_ns) {
  if (write_byte(mr::PWR_MGMT_1, mr::pwr_mgmt_1::DEVICE_RESET) != 0) {
    next_poll_ns_ = now_ns + kRetryIntervalNs;  // nothing acknowledges: retry, keep counting
    return PollStatus::kStarting;
  }
  ++counters_.resets;
  consecutive_failures_ = 0;
  configure_attempts_ = 0;
  enter(DriverState::kWaitForReset, now_ns);
  next_poll_ns_ = now_ns + kResetWaitNs;
  return PollStatus::kStarting;
}

PollStatus Mpu6050::step_wait_for_reset(std::int64_t now_ns) {
  const std::int64_t waited = now_ns - state_since_ns_;
  if (waited < kResetWaitNs) {
    next_poll_ns_ = state_since_ns_ + kResetWaitNs;
    return PollStatus::kStarting;
  }
  std::uint8_t who = 0;
  std::uint8_t pwr = 0;
  if (read_byte(mr::WHO_AM_I, who) == 0 && read_byte(mr::PWR_MGMT_1, pwr) == 0) {
    consecutive_failures_ = 0;
    const bool reset_done = (pwr & mr::pwr_mgmt_1::DEVICE_RESET) == 0;
    if (who != mr::kWhoAmIValue) {
      ++counters_.wrong_who_am_i;
      last_who_am_i_ = who;
      last_errno_ = 0;
    } else if (reset_done || waited >= kResetTimeoutNs) {
      // A register file without reset logic (i2c-stub) keeps DEVICE_RESET set; after the
      // timeout CONFIGURE rewrites PWR_MGMT_1 anyway.
      if (!reset_done)
        ++counters_.reset_bit_stuck;
      enter(DriverState::kConfigure, now_ns);
      return PollStatus::kStarting;
    }
  }
  if (waited >= kResetTimeoutNs)
    enter(DriverState::kReset, now_ns);
  else
    next_poll_ns_ = now_ns + kWaitPollNs;
  return PollStatus::kStarting;
}

PollStatus Mpu6050::step_configure(std::int64_t now_ns) {
  bool ok = true;
  for (const auto& row : table_) {
    std::uint8_t value = 0;
    if (read_byte(row.reg, value) != 0) {
      ok = false;
      break;
    }
    if (!row.matches(value)) {
      const auto wanted = static_cast<std::uint8_t>((value & ~row.clear_bits) | row.set_bits);
      if (write_byte(row.reg, wanted) != 0) {
        ok = false;
        break;
      }
    }
  }
  if (ok) {
    for (const auto& row : table_) {  // read back every row
      std::uint8_t value = 0;
      if (read_byte(row.reg, value) != 0 || !row.matches(value)) {
        ok = false;
        break;
      }
    }
  }
  if (ok && config_.use_fifo)
    ok = reset_fifo();
  if (!ok) {
    ++counters_.configure_failures;
    if (++configure_attempts_ >= kMaxConfigureAttempts)
      enter(DriverState::kReset, now_ns);
    else
      next_poll_ns_ = now_ns + kConfigureRetryNs;
    return PollStatus::kStarting;
  }
  consecutive_failures_ = 0;
  enter(DriverState::kRead, now_ns);
  last_sample_ns_.reset();
  have_last_data_ = false;
  last_data_ns_ = now_ns;
  last_change_ns_ = now_ns;
  next_check_ns_ = now_ns + config_.register_check_interval_ns;
  next_poll_ns_ = now_ns + poll_interval_ns_;
  return PollStatus::kStarting;
}

bool Mpu6050::reset_fifo() {
  const std::uint8_t user = config_.use_fifo ? mr::user_ctrl::FIFO_EN : 0;
  if (write_byte(mr::USER_CTRL, user | mr::user_ctrl::FIFO_RESET) != 0)
    return false;
  ++counters_.fifo_resets;
  return true;
}

bool Mpu6050::check_next_register() {
  const RegisterSetting& row = table_[check_row_];
  check_row_ = (check_row_ + 1) % table_.size();
  std::uint8_t value = 0;
  if (read_byte(row.reg, value) != 0)
    return true;  // a transfer failure is counted, not a mismatch
  if (row.matches(value))
    return true;
  ++counters_.register_mismatches;
  last_reg_ = row.reg;
  return false;
}

PollStatus Mpu6050::transfer_failed(std::int64_t now_ns) {
  if (consecutive_failures_ >= config_.max_consecutive_failures) {
    enter(DriverState::kReset, now_ns);
    return PollStatus::kRecovering;
  }
  return PollStatus::kBusError;
}

PollStatus Mpu6050::step_read(std::vector<RawSample>& out, std::int64_t now_ns) {
  // Keep to a fixed grid so a late wake-up does not push every later poll back (in register
  // mode each late poll would lose a sample); start a new grid when a whole interval behind.
  const std::int64_t on_grid = next_poll_ns_ + poll_interval_ns_;
  next_poll_ns_ = on_grid > now_ns ? on_grid : now_ns + poll_interval_ns_;
  const int failures_before = consecutive_failures_;
  if (config_.register_check_interval_ns > 0 && now_ns >= next_check_ns_) {
    next_check_ns_ = now_ns + config_.register_check_interval_ns;
    if (!check_next_register()) {
      enter(DriverState::kReset, now_ns);
      return PollStatus::kRecovering;
    }
  }
  if (consecutive_failures_ > failures_before)
    return transfer_failed(now_ns);

  const PollStatus status = config_.use_fifo ? read_fifo(out, now_ns) : read_registers(out, now_ns);
  if (status == PollStatus::kBusError)
    return transfer_failed(now_ns);
  consecutive_failures_ = 0;
  if (status == PollStatus::kSamples || status == PollStatus::kOverflow)
    last_data_ns_ = now_ns;

  const std::int64_t data_timeout = std::max(config_.data_timeout_ns, 5 * period_ns_);
  if (config_.data_timeout_ns > 0 && now_ns - last_data_ns_ > data_timeout) {
    ++counters_.data_timeouts;
    enter(DriverState::kReset, now_ns);
    return PollStatus::kRecovering;
  }
  const std::int64_t stuck_timeout = std::max(config_.stuck_timeout_ns, 5 * period_ns_);
  if (config_.stuck_timeout_ns > 0 && last_sample_ns_ &&
      *last_sample_ns_ - last_change_ns_ > stuck_timeout) {
    ++counters_.stuck_data;
    enter(DriverState::kReset, now_ns);
    return PollStatus::kRecovering;
  }
  return status;
}

void Mpu6050::lose_samples_since_last(std::int64_t now_ns) {
  // Everything sampled since the last delivered sample is gone; the sequence jumps by as many.
  if (last_sample_ns_) {
    const std::int64_t lost = (now_ns - *last_sample_ns_) / period_ns_;
    if (lost > 0) {
      counters_.dropped_samples += static_cast<std::uint64_t>(lost);
      next_seq_ += static_cast<std::uint64_t>(lost);
    }
  }
  last_sample_ns_ = now_ns;
}

PollStatus Mpu6050::read_fifo(std::vector<RawSample>& out, std::int64_t now_ns) {
  std::uint8_t status = 0;
  if (read_byte(mr::INT_STATUS, status) != 0)
    return PollStatus::kBusError;
  std::array<std::uint8_t, sizeof(mr::FifoCountBurst)> count_bytes{};
  if (read_block(mr::FIFO_COUNTH, count_bytes) != 0)
    return PollStatus::kBusError;
  const std::size_t count = static_cast<std::size_t>(count_bytes[0] << 8 | count_bytes[1]);
  if ((status & mr::int_status::FIFO_OFLOW_INT) != 0 || count >= mr::kFifoSizeBytes) {
    // The chip overwrote the oldest bytes, so frames are no longer aligned: discard them all.
    ++counters_.fifo_overflows;
    lose_samples_since_last(now_ns);
    return reset_fifo() ? PollStatus::kOverflow : PollStatus::kBusError;
  }
  const std::size_t frames = count / frame_bytes_;
  if (frames == 0)
    return PollStatus::kNoData;

  // Block reads of whole frames; FIFO_R_W does not auto-increment, each read pops the FIFO.
  const std::size_t frames_per_block = kMaxBlockBytes / frame_bytes_;
  std::array<std::uint8_t, kMaxBlockBytes> block{};
  std::size_t emitted = 0;
  while (emitted < frames) {
    const std::size_t n = std::min(frames_per_block, frames - emitted);
    if (read_block(mr::FIFO_R_W, std::span(block.data(), n * frame_bytes_)) != 0) {
      // Part of the FIFO may have been popped: alignment is unknown, start afresh.
      lose_samples_since_last(now_ns);
      reset_fifo();
      return PollStatus::kBusError;
    }
    for (std::size_t i = 0; i < n; ++i, ++emitted) {
      // The newest frame was sampled within one period before now; older ones a period apart.
      const auto age = static_cast<std::int64_t>(frames - 1 - emitted);
      emit(out, block.data() + i * frame_bytes_, now_ns - age * period_ns_ - period_ns_ / 2);
    }
  }
  return PollStatus::kSamples;
}

PollStatus Mpu6050::read_registers(std::vector<RawSample>& out, std::int64_t now_ns) {
  std::array<std::uint8_t, sizeof(mr::StatusAndDataBurst)> burst{};
  if (read_block(mr::INT_STATUS, burst) != 0)
    return PollStatus::kBusError;
  const bool ready = (burst[0] & mr::int_status::DATA_RDY_INT) != 0;
  if (config_.require_data_ready && !ready)
    return PollStatus::kNoData;
  // The same 14 bytes again are the same sample: a register file whose DATA_RDY does not clear
  // on read (i2c-stub with a feeder), or a poll between two samples without data-ready. A live
  // sensor's noise makes an exact repeat of all seven words practically impossible.
  std::array<std::uint8_t, sizeof(mr::SensorDataBurst)> data{};
  std::copy(burst.begin() + 1, burst.end(), data.begin());
  if (have_last_data_ && data == last_data_) {
    ++counters_.repeated_reads;
    return PollStatus::kNoData;
  }
  last_data_ = data;
  have_last_data_ = true;
  // Data-ready came within the last poll interval: the sample is about half of it old.
  const std::int64_t estimate_ns = now_ns - poll_interval_ns_ / 2;
  if (last_sample_ns_) {
    // Consecutive samples are one period apart (the raw estimates to within a poll interval);
    // a gap that rounds to n > 1 periods means n - 1 data-ready flags came and went unseen.
    const std::int64_t gap = estimate_ns - last_estimate_ns_;
    const std::int64_t periods = (gap + period_ns_ / 2) / period_ns_;
    if (periods > 1) {
      counters_.dropped_samples += static_cast<std::uint64_t>(periods - 1);
      next_seq_ += static_cast<std::uint64_t>(periods - 1);
    }
  }
  last_estimate_ns_ = estimate_ns;
  emit(out, burst.data() + 1, estimate_ns);
  return PollStatus::kSamples;
}

std::int64_t Mpu6050::timestamp(std::int64_t estimate_ns) const {
  if (!last_sample_ns_)
    return estimate_ns;
  // The estimate is only good to half a period (when in the last period the chip sampled is
  // unknown); one period after the previous sample is exact but drifts with the chip's clock.
  // Follow the continuation and pull it towards the estimates slowly; re-synchronise after a gap.
  const std::int64_t continued = *last_sample_ns_ + period_ns_;
  const std::int64_t error = estimate_ns - continued;
  if (error > period_ns_ || error < -period_ns_)
    return std::max(estimate_ns, *last_sample_ns_ + 1);
  return continued + error / 16;
}

void Mpu6050::emit(std::vector<RawSample>& out, const std::uint8_t* frame,
                   std::int64_t estimate_ns) {
  RawSample s;
  s.seq = next_seq_++;
  s.t_ns = timestamp(estimate_ns);
  bool changed = false;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    s.accel_counts[axis] = be16(frame + 2 * axis);
    changed = changed || s.accel_counts[axis] != last_accel_[axis];
  }
  s.temp_counts = be16(frame + 6);
  s.has_gyro = !config_.use_fifo || config_.fifo_gyro;
  if (s.has_gyro) {
    for (std::size_t axis = 0; axis < 3; ++axis)
      s.gyro_counts[axis] = be16(frame + 8 + 2 * axis);
  }
  s.accel_range_g = static_cast<std::uint8_t>(config_.accel_range_g);
  if (changed || !last_sample_ns_) {
    last_accel_ = s.accel_counts;
    last_change_ns_ = s.t_ns;
  }
  last_sample_ns_ = s.t_ns;
  ++counters_.samples;
  out.push_back(s);
}

}  // namespace accelcal::sensor
