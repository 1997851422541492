// Start-up through RESET -> WAIT_FOR_RESET -> CONFIGURE -> READ, the configuration read back
// from the chip's registers, every accelerometer range with the counts -> g conversion per axis.
#include <gtest/gtest.h>

#include <cmath>

#include "sensor/mpu6050_registers.hpp"
#include "sensor/raw_sample.hpp"
#include "sensor_test_support.hpp"

namespace accelcal::sensor {
namespace {

namespace mr = mpu6050;
using testing::kMs;
using testing::kS;
using testing::Rig;

TEST(Mpu6050Configure, StartsAndWritesTheTable) {
  Rig rig({.rate_hz = 200, .accel_range_g = 8, .gyro_range_dps = 1000});
  EXPECT_EQ(rig.driver.state(), DriverState::kReset);
  ASSERT_TRUE(rig.start());
  EXPECT_EQ(rig.driver.counters().resets, 1u);
  EXPECT_EQ(rig.driver.smplrt_div(), 4);  // 1 kHz / (1 + 4) = 200 Hz
  EXPECT_DOUBLE_EQ(rig.driver.sample_rate_hz(), 200.0);
  EXPECT_EQ(rig.driver.sample_period_ns(), 5 * kMs);
  EXPECT_EQ(rig.chip.peek(mr::SMPLRT_DIV), 4);
  EXPECT_EQ(rig.chip.peek(mr::CONFIG) & mr::config::DLPF_CFG_MASK, rig.driver.dlpf_cfg());
  EXPECT_EQ(rig.driver.dlpf_cfg(), 2);  // 94 Hz < 100 Hz
  EXPECT_EQ((rig.chip.peek(mr::ACCEL_CONFIG) & mr::accel_config::AFS_SEL_MASK) >> 3, 2);
  EXPECT_EQ((rig.chip.peek(mr::GYRO_CONFIG) & mr::gyro_config::FS_SEL_MASK) >> 3, 2);
  EXPECT_EQ(rig.chip.peek(mr::PWR_MGMT_1), mr::pwr_mgmt_1::CLKSEL_PLL_XGYRO);  // awake, PLL
  EXPECT_FALSE(rig.chip.sleeping());
  EXPECT_EQ(rig.chip.peek(mr::FIFO_EN), mr::fifo_en::ACCEL_FIFO_EN | mr::fifo_en::TEMP_FIFO_EN);
  EXPECT_EQ(rig.chip.peek(mr::USER_CTRL), mr::user_ctrl::FIFO_EN);
  EXPECT_EQ(rig.chip.sample_period_ns(), rig.driver.sample_period_ns());
  for (const auto& row : rig.driver.register_table())
    EXPECT_TRUE(row.matches(rig.chip.peek(row.reg))) << "register " << int(row.reg);
}

TEST(Mpu6050Configure, WaitsTheDatasheetTimeAfterReset) {
  Rig rig;
  std::vector<RawSample> out;
  rig.driver.poll(out, rig.clock.now_ns());  // writes DEVICE_RESET
  EXPECT_EQ(rig.driver.state(), DriverState::kWaitForReset);
  EXPECT_EQ(rig.driver.next_poll_ns() - rig.clock.now_ns(), Mpu6050::kResetWaitNs);
  EXPECT_EQ(rig.chip.stats().device_resets, 1u);
}

TEST(Mpu6050Configure, RegisterModeUsesDataReady) {
  Rig rig({.rate_hz = 100, .use_fifo = false});
  ASSERT_TRUE(rig.start());
  EXPECT_EQ(rig.chip.peek(mr::FIFO_EN), 0);
  EXPECT_EQ(rig.chip.peek(mr::INT_ENABLE), mr::int_enable::DATA_RDY_EN);
  rig.samples.clear();
  rig.run_for(2 * kS);
  EXPECT_NEAR(static_cast<double>(rig.samples.size()), 200.0, 2.0);
  EXPECT_TRUE(testing::contiguous(rig.samples));
  EXPECT_TRUE(rig.samples.back().has_gyro);
}

TEST(Mpu6050Configure, RegisterModeCountsMissedDataReady) {
  Rig rig({.rate_hz = 100, .use_fifo = false});
  ASSERT_TRUE(rig.start());
  rig.run_for(500 * kMs);
  const std::uint64_t seq_before = rig.samples.back().seq;
  const std::size_t before = rig.samples.size();
  rig.clock.advance(40 * kMs);  // the loop sleeps through four sample periods
  rig.run_for(500 * kMs);
  const std::uint64_t dropped = rig.driver.counters().dropped_samples;
  EXPECT_GE(dropped, 3u);
  EXPECT_LE(dropped, 4u);
  EXPECT_EQ(rig.samples[before].seq, seq_before + 1 + dropped);
}

TEST(Mpu6050Configure, RealisedRateIsTheNearestDivider) {
  for (int rate : {4, 10, 50, 100, 125, 200, 250, 333, 500, 1000}) {
    Rig rig({.rate_hz = rate});
    const double realised = rig.driver.sample_rate_hz();
    EXPECT_NEAR(realised, rate, rate * 0.02) << rate;
    EXPECT_EQ(rig.driver.sample_period_ns(),
              static_cast<std::int64_t>(1 + rig.driver.smplrt_div()) * kMs);
  }
}

// Every range: a known force per axis comes back in g within one LSB, and the scale is the
// datasheet's.
TEST(Mpu6050Configure, EveryRangeConvertsCountsToGPerAxis) {
  const std::array<double, 3> force_g{0.37, -0.81, 1.23};
  for (std::size_t i = 0; i < mr::kAccelRangesG.size(); ++i) {
    const int range = mr::kAccelRangesG[i];
    Rig rig({.rate_hz = 100, .accel_range_g = range, .stuck_timeout_ns = 0}, {},
            still_physics(force_g, 30.0));
    ASSERT_TRUE(rig.start()) << range;
    rig.run_for(200 * kMs);
    ASSERT_FALSE(rig.samples.empty()) << range;
    const RawSample& s = rig.samples.back();
    EXPECT_EQ(s.accel_range_g, range);
    EXPECT_DOUBLE_EQ(accel_counts_per_g(range), mr::kAccelCountsPerG[i]);
    EXPECT_DOUBLE_EQ(rig.driver.accel_counts_per_g(), mr::kAccelCountsPerG[i]);
    const Sample converted = to_sample(s);
    for (int axis = 0; axis < 3; ++axis) {
      const double expected = std::clamp(force_g[axis], -double(range), double(range));
      EXPECT_NEAR(accel_g(s, axis), expected, 1.0 / mr::kAccelCountsPerG[i])
          << "range " << range << " axis " << axis;
      EXPECT_DOUBLE_EQ(converted.v[axis], accel_g(s, axis));
      EXPECT_EQ(s.accel_counts[static_cast<std::size_t>(axis)],
                static_cast<std::int16_t>(std::lround(expected * mr::kAccelCountsPerG[i])));
    }
    EXPECT_NEAR(converted.temp_c, 30.0, 1.0 / 340.0);
  }
}

TEST(Mpu6050Configure, SaturatesAtTheRange) {
  Rig rig({.accel_range_g = 2, .stuck_timeout_ns = 0}, {}, still_physics({3.0, -3.0, 0.5}));
  ASSERT_TRUE(rig.start());
  rig.run_for(100 * kMs);
  ASSERT_FALSE(rig.samples.empty());
  EXPECT_EQ(rig.samples.back().accel_counts[0], 32767);
  EXPECT_EQ(rig.samples.back().accel_counts[1], -32768);
}

TEST(RawSample, TemperatureFormula) {
  EXPECT_DOUBLE_EQ(temp_c_from_counts(0), 36.53);
  EXPECT_DOUBLE_EQ(temp_c_from_counts(340), 37.53);
  EXPECT_DOUBLE_EQ(temp_c_from_counts(-3400), 26.53);
}

}  // namespace
}  // namespace accelcal::sensor
