#include "sensor/sim_chip.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace accelcal::sensor {

namespace mr = mpu6050;

PhysicsSource still_physics(std::array<double, 3> accel_g, double temp_c) {
  return [accel_g, temp_c](std::int64_t) {
    PhysicsSample s;
    s.accel_g = accel_g;
    s.temp_c = temp_c;
    return s;
  };
}

namespace {

std::int16_t saturate_round(double v) {
  const double r = std::round(v);
  return static_cast<std::int16_t>(std::clamp(r, -32768.0, 32767.0));
}

void put_be16(std::uint8_t* p, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  p[0] = static_cast<std::uint8_t>(u >> 8);
  p[1] = static_cast<std::uint8_t>(u & 0xFF);
}

}  // namespace

SimChip::SimChip(ClockSource clock, PhysicsSource physics, SimChipOptions options)
    : clock_(std::move(clock)), physics_(std::move(physics)), options_(std::move(options)) {
  load_defaults();
}

void SimChip::load_defaults() noexcept {
  regs_.fill(0);
  regs_[mr::PWR_MGMT_1] = mr::kPwrMgmt1Reset;
  regs_[mr::WHO_AM_I] = options_.who_am_i;
  fifo_head_ = 0;
  fifo_size_ = 0;
  next_sample_ns_.reset();
  stuck_ = false;
  stuck_sample_.reset();
}

bool SimChip::sleeping() const {
  return (regs_[mr::PWR_MGMT_1] & mr::pwr_mgmt_1::SLEEP) != 0;
}

std::int64_t SimChip::sample_period_ns() const {
  const std::uint8_t dlpf = regs_[mr::CONFIG] & mr::config::DLPF_CFG_MASK;
  const int base =
      (dlpf == 0 || dlpf == 7) ? mr::kGyroOutputRateDlpfOffHz : mr::kGyroOutputRateDlpfOnHz;
  return (1 + static_cast<std::int64_t>(regs_[mr::SMPLRT_DIV])) * 1'000'000'000 / base;
}

bool SimChip::running(std::int64_t now_ns) const noexcept {
  return connected_ && !sleeping() && !(resetting_until_ns_ && now_ns < *resetting_until_ns_);
}

void SimChip::restart_sampling(std::int64_t now_ns) noexcept {
  next_sample_ns_ = now_ns + sample_period_ns();
}

void SimChip::advance(std::int64_t now_ns) noexcept {
  if (resetting_until_ns_ && now_ns >= *resetting_until_ns_)
    resetting_until_ns_.reset();
  if (!running(now_ns)) {
    next_sample_ns_.reset();
    return;
  }
  if (!next_sample_ns_) {
    restart_sampling(now_ns);
    return;
  }
  if (now_ns < *next_sample_ns_)
    return;
  const std::int64_t period = sample_period_ns();
  std::int64_t due = (now_ns - *next_sample_ns_) / period + 1;
  // After a long silence only the newest samples can still be in the FIFO; skip the rest
  // (they would have overflowed it) instead of computing each.
  const auto keep = static_cast<std::int64_t>(mr::kFifoSizeBytes) + 2;
  if (due > keep) {
    const std::int64_t skipped = due - keep;
    if ((regs_[mr::USER_CTRL] & mr::user_ctrl::FIFO_EN) != 0 && regs_[mr::FIFO_EN] != 0) {
      stats_.fifo_overflows += static_cast<std::uint64_t>(skipped);
      if (regs_[mr::INT_ENABLE] & mr::int_enable::FIFO_OFLOW_EN)
        regs_[mr::INT_STATUS] |= mr::int_status::FIFO_OFLOW_INT;
    }
    stats_.samples_generated += static_cast<std::uint64_t>(skipped);
    *next_sample_ns_ += skipped * period;
    due = keep;
  }
  for (std::int64_t i = 0; i < due; ++i) {
    produce(*next_sample_ns_);
    *next_sample_ns_ += period;
  }
}

void SimChip::produce(std::int64_t t_ns) noexcept {
  ++stats_.samples_generated;
  PhysicsSample p;
  if (stuck_) {
    if (!stuck_sample_)
      stuck_sample_ = last_sample_;
    p = *stuck_sample_;
  } else {
    p = physics_ ? physics_(t_ns) : PhysicsSample{};
  }
  last_sample_ = p;

  const unsigned afs =
      (regs_[mr::ACCEL_CONFIG] & mr::accel_config::AFS_SEL_MASK) >> mr::accel_config::AFS_SEL_SHIFT;
  const unsigned gfs =
      (regs_[mr::GYRO_CONFIG] & mr::gyro_config::FS_SEL_MASK) >> mr::gyro_config::FS_SEL_SHIFT;
  std::array<std::uint8_t, sizeof(mr::SensorDataBurst)> data{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    put_be16(&data[2 * axis], saturate_round(p.accel_g[axis] * mr::kAccelCountsPerG[afs]));
    put_be16(&data[8 + 2 * axis], saturate_round(p.gyro_dps[axis] * mr::kGyroCountsPerDps[gfs]));
  }
  put_be16(&data[6], saturate_round((p.temp_c - mr::kTempOffsetC) * mr::kTempCountsPerC));
  std::copy(data.begin(), data.end(), regs_.begin() + mr::ACCEL_XOUT_H);
  if (regs_[mr::INT_ENABLE] & mr::int_enable::DATA_RDY_EN)
    regs_[mr::INT_STATUS] |= mr::int_status::DATA_RDY_INT;

  if ((regs_[mr::USER_CTRL] & mr::user_ctrl::FIFO_EN) == 0)
    return;
  // FIFO_EN selects groups; they enter the FIFO in register order (section 4.7).
  const std::uint8_t en = regs_[mr::FIFO_EN];
  bool overwrote = false;
  auto push_range = [this, &data, &overwrote](std::size_t first, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      overwrote = fifo_push(data[first + i]) || overwrote;
  };
  if (en & mr::fifo_en::ACCEL_FIFO_EN)
    push_range(0, 6);
  if (en & mr::fifo_en::TEMP_FIFO_EN)
    push_range(6, 2);
  if (en & mr::fifo_en::XG_FIFO_EN)
    push_range(8, 2);
  if (en & mr::fifo_en::YG_FIFO_EN)
    push_range(10, 2);
  if (en & mr::fifo_en::ZG_FIFO_EN)
    push_range(12, 2);
  if (overwrote)
    ++stats_.fifo_overflows;
}

bool SimChip::fifo_push(std::uint8_t byte) noexcept {
  bool overwrote = false;
  if (fifo_size_ == mr::kFifoSizeBytes) {
    // Full: the oldest byte is lost (register map section 4.31).
    fifo_head_ = (fifo_head_ + 1) % mr::kFifoSizeBytes;
    --fifo_size_;
    overwrote = true;
    if (regs_[mr::INT_ENABLE] & mr::int_enable::FIFO_OFLOW_EN)
      regs_[mr::INT_STATUS] |= mr::int_status::FIFO_OFLOW_INT;
  }
  fifo_[(fifo_head_ + fifo_size_) % mr::kFifoSizeBytes] = byte;
  ++fifo_size_;
  return overwrote;
}

int SimChip::begin_transfer(std::uint8_t address) noexcept {
  ++stats_.transfers;
  const std::int64_t now = clock_();
  int err = 0;
  if (address != options_.address || !connected_)
    err = ENXIO;
  else if (resetting_until_ns_ && now < *resetting_until_ns_)
    err = ENXIO;  // busy resetting: the address is not acknowledged
  else if (fail_remaining_ > 0) {
    --fail_remaining_;
    err = fail_errnum_;
  }
  if (err != 0) {
    ++stats_.failed_transfers;
    return err;
  }
  advance(now);
  return 0;
}

std::uint8_t SimChip::read_register(std::uint8_t reg) noexcept {
  if (reg >= regs_.size())
    return 0;
  if (reg == mr::FIFO_R_W) {
    if (fifo_size_ > 0) {
      fifo_last_read_ = fifo_[fifo_head_];
      fifo_head_ = (fifo_head_ + 1) % mr::kFifoSizeBytes;
      --fifo_size_;
    }
    return fifo_last_read_;  // an empty FIFO repeats the last byte read
  }
  if (reg == mr::FIFO_COUNTH)
    return static_cast<std::uint8_t>(fifo_size_ >> 8);
  if (reg == mr::FIFO_COUNTL)
    return static_cast<std::uint8_t>(fifo_size_ & 0xFF);
  const std::uint8_t value = regs_[reg];
  if (reg == mr::INT_STATUS)
    regs_[reg] = 0;  // cleared by reading (INT_RD_CLEAR = 0)
  return value;
}

void SimChip::write_register(std::uint8_t reg, std::uint8_t value, std::int64_t now_ns) noexcept {
  switch (reg) {
    case mr::WHO_AM_I:
    case mr::INT_STATUS:
    case mr::FIFO_COUNTH:
    case mr::FIFO_COUNTL:
      return;  // read-only
    case mr::FIFO_R_W:
      (void)fifo_push(value);
      return;
    case mr::PWR_MGMT_1:
      if (value & mr::pwr_mgmt_1::DEVICE_RESET) {
        load_defaults();
        ++stats_.device_resets;
        resetting_until_ns_ = now_ns + options_.reset_duration_ns;
        return;
      }
      regs_[reg] = value;
      return;
    case mr::USER_CTRL:
      if (value & mr::user_ctrl::FIFO_RESET) {
        fifo_head_ = 0;
        fifo_size_ = 0;
      }
      if (value & mr::user_ctrl::SIG_COND_RESET)
        std::fill(regs_.begin() + mr::ACCEL_XOUT_H, regs_.begin() + mr::GYRO_ZOUT_L + 1, 0);
      // The reset bits clear themselves.
      regs_[reg] = value & ~(mr::user_ctrl::FIFO_RESET | mr::user_ctrl::I2C_MST_RESET |
                             mr::user_ctrl::SIG_COND_RESET);
      return;
    case mr::SIGNAL_PATH_RESET:
      return;  // self-clearing
    case mr::SMPLRT_DIV:
    case mr::CONFIG:
      regs_[reg] = value;
      if (next_sample_ns_)
        restart_sampling(now_ns);  // the sample clock restarts at the new rate
      return;
    default:
      if (reg >= mr::ACCEL_XOUT_H && reg <= mr::GYRO_ZOUT_L)
        return;  // data registers are read-only
      if (reg < regs_.size())
        regs_[reg] = value;
  }
}

int SimChip::probe(std::uint8_t address) noexcept {
  return begin_transfer(address);
}

int SimChip::read_byte(std::uint8_t address, std::uint8_t reg, std::uint8_t& value) noexcept {
  if (int err = begin_transfer(address))
    return err;
  value = read_register(reg);
  return 0;
}

int SimChip::write_byte(std::uint8_t address, std::uint8_t reg, std::uint8_t value) noexcept {
  const std::int64_t now = clock_();
  if (int err = begin_transfer(address))
    return err;
  write_register(reg, value, now);
  if (running(now) && !next_sample_ns_)
    restart_sampling(now);  // just woken: the first sample is one period away
  return 0;
}

int SimChip::read_block(std::uint8_t address, std::uint8_t reg,
                        std::span<std::uint8_t> out) noexcept {
  if (out.empty() || out.size() > kMaxBlockBytes)
    return EINVAL;
  if (int err = begin_transfer(address))
    return err;
  // The register pointer auto-increments, except on FIFO_R_W where each byte pops the FIFO.
  std::uint8_t r = reg;
  for (auto& byte : out) {
    byte = read_register(r);
    if (r != mr::FIFO_R_W)
      ++r;
  }
  return 0;
}

void SimChip::fail_next_transfers(int count, int errnum) {
  fail_remaining_ = std::max(count, 0);
  fail_errnum_ = errnum;
}

void SimChip::disconnect() {
  connected_ = false;
  next_sample_ns_.reset();
}

void SimChip::reconnect(bool power_cycled) {
  connected_ = true;
  if (power_cycled) {
    load_defaults();
    ++stats_.device_resets;
  }
}

void SimChip::spontaneous_reset() {
  load_defaults();
  ++stats_.device_resets;
}

void SimChip::set_stuck(bool stuck) {
  stuck_ = stuck;
  if (!stuck)
    stuck_sample_.reset();
}

void SimChip::set_who_am_i(std::uint8_t who_am_i) {
  options_.who_am_i = who_am_i;
  regs_[mr::WHO_AM_I] = who_am_i;
}

void SimChip::set_physics(PhysicsSource physics) {
  physics_ = std::move(physics);
}

std::uint8_t SimChip::peek(std::uint8_t reg) const {
  if (reg == mr::FIFO_COUNTH)
    return static_cast<std::uint8_t>(fifo_size_ >> 8);
  if (reg == mr::FIFO_COUNTL)
    return static_cast<std::uint8_t>(fifo_size_ & 0xFF);
  return reg < regs_.size() ? regs_[reg] : 0;
}

void SimChip::poke(std::uint8_t reg, std::uint8_t value) {
  if (reg < regs_.size())
    regs_[reg] = value;
}

}  // namespace accelcal::sensor
