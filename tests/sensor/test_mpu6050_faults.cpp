// Each injected fault and the recovery from it: NACK and EIO bursts, disconnect and reconnect,
// a spontaneous reset caught by the register re-check (and by the data timeout), a register
// changed behind the driver's back, stuck data.
#include <gtest/gtest.h>

#include <cerrno>

#include "sensor/mpu6050_registers.hpp"
#include "sensor_test_support.hpp"

namespace accelcal::sensor {
namespace {

namespace mr = mpu6050;
using testing::kMs;
using testing::kS;
using testing::Rig;

TEST(Mpu6050Faults, ShortNackBurstIsCountedWithoutAReset) {
  for (int errnum : {EREMOTEIO, EIO, ETIMEDOUT}) {
    Rig rig({.rate_hz = 1000});
    ASSERT_TRUE(rig.start());
    rig.run_for(500 * kMs);
    rig.chip.fail_next_transfers(3, errnum);
    rig.run_for(500 * kMs);
    const auto& c = rig.driver.counters();
    EXPECT_EQ(c.bad_transfers, 3u) << errnum;
    EXPECT_EQ(c.resets, 1u) << errnum;
    EXPECT_EQ(rig.driver.last_errno(), errnum);
    EXPECT_TRUE(rig.driver.streaming());
    EXPECT_GT(rig.count(PollStatus::kBusError), 0u);
    EXPECT_NEAR(static_cast<double>(rig.samples.size()), 1000.0, 25.0);
  }
}

TEST(Mpu6050Faults, LongErrorBurstResetsAndRecovers) {
  Rig rig({.rate_hz = 200});
  ASSERT_TRUE(rig.start());
  rig.run_for(500 * kMs);
  // Ten failures in a row in READ, then RESET retries every 100 ms until the burst ends.
  rig.chip.fail_next_transfers(25, EIO);
  rig.run_for(3 * kS);
  const auto& c = rig.driver.counters();
  EXPECT_EQ(c.bad_transfers, 25u);
  EXPECT_GE(c.resets, 2u);
  EXPECT_GT(rig.count(PollStatus::kRecovering), 0u);
  EXPECT_TRUE(rig.driver.streaming());
  EXPECT_NE(rig.driver.last_failure().find("I/O error"), std::string::npos)
      << rig.driver.last_failure();
}

TEST(Mpu6050Faults, DisconnectAndReconnect) {
  Rig rig({.rate_hz = 500});
  ASSERT_TRUE(rig.start());
  rig.run_for(500 * kMs);
  rig.chip.disconnect();
  rig.run_for(2 * kS);
  EXPECT_FALSE(rig.driver.streaming());
  EXPECT_EQ(rig.driver.last_errno(), ENXIO);
  const std::string failure = rig.driver.last_failure();
  EXPECT_NE(failure.find("sim address 0x68 register 0x6b (PWR_MGMT_1)"), std::string::npos)
      << failure;
  EXPECT_NE(failure.find("AD0"), std::string::npos) << failure;
  const std::size_t during = rig.samples.size();
  rig.run_for(1 * kS);
  EXPECT_EQ(rig.samples.size(), during);  // nothing while unplugged

  rig.chip.reconnect(/*power_cycled=*/true);
  rig.run_for(1 * kS);
  EXPECT_TRUE(rig.driver.streaming());
  EXPECT_GT(rig.samples.size(), during + 300);
  EXPECT_GE(rig.driver.counters().resets, 2u);
  EXPECT_FALSE(rig.chip.sleeping());
}

TEST(Mpu6050Faults, RegisterCheckCatchesASpontaneousReset) {
  // Data timeout off: only the one-register-per-100-ms re-check can notice.
  Rig rig({.rate_hz = 500, .data_timeout_ns = 0, .stuck_timeout_ns = 0});
  ASSERT_TRUE(rig.start());
  rig.run_for(1 * kS);
  rig.chip.spontaneous_reset();
  EXPECT_TRUE(rig.chip.sleeping());
  const std::int64_t table_round =
      static_cast<std::int64_t>(rig.driver.register_table().size()) * 100 * kMs;
  rig.run_for(table_round + 100 * kMs);
  const auto& c = rig.driver.counters();
  EXPECT_EQ(c.register_mismatches, 1u);
  EXPECT_EQ(c.resets, 2u);
  EXPECT_EQ(c.data_timeouts, 0u);
  rig.run_for(500 * kMs);
  EXPECT_TRUE(rig.driver.streaming());
  EXPECT_FALSE(rig.chip.sleeping());
  for (const auto& row : rig.driver.register_table())
    EXPECT_TRUE(row.matches(rig.chip.peek(row.reg))) << int(row.reg);
}

TEST(Mpu6050Faults, DataTimeoutCatchesASpontaneousReset) {
  Rig rig({.rate_hz = 500, .register_check_interval_ns = 0});
  ASSERT_TRUE(rig.start());
  rig.run_for(1 * kS);
  rig.chip.spontaneous_reset();
  rig.run_for(400 * kMs);  // more than the 250 ms timeout
  EXPECT_EQ(rig.driver.counters().data_timeouts, 1u);
  EXPECT_EQ(rig.driver.counters().resets, 2u);
  rig.run_for(500 * kMs);
  EXPECT_TRUE(rig.driver.streaming());
}

TEST(Mpu6050Faults, ChangedRangeRegisterIsRestored) {
  Rig rig({.rate_hz = 200, .accel_range_g = 4});
  ASSERT_TRUE(rig.start());
  rig.run_for(500 * kMs);
  // A glitch flips ACCEL_CONFIG to +-16 g while data keeps flowing.
  rig.chip.poke(mr::ACCEL_CONFIG, 3 << mr::accel_config::AFS_SEL_SHIFT);
  rig.run_for(2 * kS);
  EXPECT_EQ(rig.driver.counters().register_mismatches, 1u);
  EXPECT_EQ((rig.chip.peek(mr::ACCEL_CONFIG) & mr::accel_config::AFS_SEL_MASK) >> 3, 1);
  EXPECT_TRUE(rig.driver.streaming());
}

TEST(Mpu6050Faults, StuckDataResetsTheChip) {
  Rig rig({.rate_hz = 200});
  ASSERT_TRUE(rig.start());
  rig.run_for(500 * kMs);
  rig.chip.set_stuck(true);
  rig.run_for(1500 * kMs);
  EXPECT_EQ(rig.driver.counters().stuck_data, 1u);
  EXPECT_GE(rig.driver.counters().resets, 2u);
  rig.samples.clear();
  rig.run_for(500 * kMs);
  ASSERT_GT(rig.samples.size(), 50u);
  EXPECT_NE(rig.samples.front().accel_counts, rig.samples.back().accel_counts);
}

// A plain register file like the kernel's i2c-stub: writes are stored, reads return what was
// written, block reads auto-increment, nothing resets itself. The QEMU tests run the driver on
// exactly that, with a feeder writing WHO_AM_I, INT_STATUS and the data registers.
class RegisterFileBus final : public I2cBus {
 public:
  RegisterFileBus() {
    regs_[mr::WHO_AM_I] = mr::kWhoAmIValue;
    regs_[mr::INT_STATUS] = mr::int_status::DATA_RDY_INT;
    regs_[mr::ACCEL_ZOUT_H] = 0x40;  // 16384 counts: 1 g at +-2 g
  }
  const std::string& name() const override { return name_; }
  int probe(std::uint8_t address) noexcept override { return address == 0x68 ? 0 : ENXIO; }
  int read_byte(std::uint8_t address, std::uint8_t reg, std::uint8_t& value) noexcept override {
    value = regs_[reg];
    return probe(address);
  }
  int write_byte(std::uint8_t address, std::uint8_t reg, std::uint8_t value) noexcept override {
    regs_[reg] = value;
    return probe(address);
  }
  int read_block(std::uint8_t address, std::uint8_t reg,
                 std::span<std::uint8_t> out) noexcept override {
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = regs_[(reg + i) & 0xFF];
    return probe(address);
  }
  void wiggle(int i) { regs_[mr::ACCEL_XOUT_L] = static_cast<std::uint8_t>(i); }

 private:
  std::string name_ = "/dev/i2c-0";
  std::array<std::uint8_t, 256> regs_{};
};

TEST(Mpu6050Faults, RegisterModeRunsOnAStubLikeRegisterFile) {
  for (bool require_data_ready : {true, false}) {
    RegisterFileBus bus;
    Mpu6050 driver(bus,
                   {.rate_hz = 100, .use_fifo = false, .require_data_ready = require_data_ready});
    EXPECT_EQ(driver.probe(), 0x68);
    std::vector<RawSample> out;
    std::int64_t now = kS;
    int feeder_samples = 0;
    std::int64_t next_feed = now;
    while (now < 6 * kS) {
      now = std::max(now, driver.next_poll_ns());
      // The feeder writes a new sample every 10 ms; DATA_RDY stays set (nothing clears it).
      while (next_feed <= now) {
        bus.wiggle(++feeder_samples);
        next_feed += 10 * kMs;
      }
      driver.poll(out, now);
    }
    EXPECT_TRUE(driver.streaming());
    EXPECT_EQ(driver.counters().reset_bit_stuck, 1u);  // DEVICE_RESET never cleared itself
    if (require_data_ready) {  // polled twice per period: every other read repeats the last
      EXPECT_GT(driver.counters().repeated_reads, 300u);
    }
    // Streaming from about t = 2.1 s (1 s waiting for the reset bit): ~390 samples, each once.
    EXPECT_NEAR(static_cast<double>(out.size()), 390.0, 15.0) << require_data_ready;
    for (std::size_t k = 1; k < out.size(); ++k)
      ASSERT_NE(out[k].accel_counts, out[k - 1].accel_counts) << k;
    EXPECT_NEAR(accel_g(out.back(), 2), 1.0, 1e-3);
    EXPECT_LE(driver.counters().dropped_samples, 2u);
  }
}

}  // namespace
}  // namespace accelcal::sensor
