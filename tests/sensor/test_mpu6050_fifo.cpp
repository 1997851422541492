// FIFO mode: 1 kHz sustained without a lost sample (virtual clock), time stamps a period apart,
// overflow detected, counted, the FIFO reset and the sequence jumping by the samples lost.
#include <gtest/gtest.h>

#include "sensor/mpu6050_registers.hpp"
#include "sensor_test_support.hpp"

namespace accelcal::sensor {
namespace {

using testing::kMs;
using testing::kS;
using testing::Rig;

TEST(Mpu6050Fifo, SustainsOneKilohertzWithoutLoss) {
  for (bool gyro : {false, true}) {
    Rig rig({.rate_hz = 1000, .fifo_gyro = gyro});
    ASSERT_TRUE(rig.start());
    const std::uint64_t generated_before = rig.chip.stats().samples_generated;
    rig.run_for(10 * kS);
    const std::uint64_t generated = rig.chip.stats().samples_generated - generated_before;
    const auto& c = rig.driver.counters();
    // Every sample the chip made reached us, except those still in the FIFO at the end.
    EXPECT_GE(rig.samples.size() + rig.chip.fifo_bytes() / rig.driver.fifo_frame_bytes(),
              generated);
    EXPECT_NEAR(static_cast<double>(rig.samples.size()), 10000.0, 25.0);
    EXPECT_TRUE(testing::contiguous(rig.samples));
    EXPECT_EQ(c.dropped_samples, 0u);
    EXPECT_EQ(c.fifo_overflows, 0u);
    EXPECT_EQ(c.bad_transfers, 0u);
    EXPECT_EQ(c.resets, 1u);
    EXPECT_EQ(rig.chip.stats().fifo_overflows, 0u);
    EXPECT_EQ(rig.samples.front().has_gyro, gyro);
    // Time stamps strictly increase and sit one period apart (within 10 %).
    const std::int64_t period = rig.driver.sample_period_ns();
    for (std::size_t i = 1; i < rig.samples.size(); ++i) {
      const std::int64_t dt = rig.samples[i].t_ns - rig.samples[i - 1].t_ns;
      ASSERT_GT(dt, period * 9 / 10) << i;
      ASSERT_LT(dt, period * 11 / 10) << i;
    }
  }
}

TEST(Mpu6050Fifo, PollIntervalLeavesRoomInTheFifo) {
  Rig rig({.rate_hz = 1000, .fifo_gyro = true});
  const std::int64_t fill_ns = static_cast<std::int64_t>(mpu6050::kFifoSizeBytes / 14) * kMs;
  EXPECT_LE(rig.driver.poll_interval_ns() * 3, fill_ns);
  EXPECT_GE(rig.driver.max_samples_per_poll(), 73u);
}

TEST(Mpu6050Fifo, OverflowIsDetectedCountedAndRecovered) {
  Rig rig({.rate_hz = 1000, .fifo_gyro = true, .data_timeout_ns = 0});
  ASSERT_TRUE(rig.start());
  rig.run_for(1 * kS);
  const std::size_t before = rig.samples.size();
  const std::uint64_t last_seq = rig.samples.back().seq;
  // The loop stalls for 300 ms: 300 frames of 14 bytes do not fit in 1024 bytes.
  rig.clock.advance(300 * kMs);
  rig.run_for(1 * kS);
  const auto& c = rig.driver.counters();
  EXPECT_EQ(c.fifo_overflows, 1u);
  EXPECT_GE(c.fifo_resets, 2u);  // the start plus the overflow
  EXPECT_GT(rig.count(PollStatus::kOverflow), 0u);
  EXPECT_EQ(c.resets, 1u);  // an overflow does not reset the chip
  EXPECT_NEAR(static_cast<double>(c.dropped_samples), 300.0, 25.0);
  // After the stall the sequence jumps by exactly the dropped count and is contiguous again.
  ASSERT_GT(rig.samples.size(), before);
  EXPECT_EQ(rig.samples[before].seq, last_seq + 1 + c.dropped_samples);
  std::vector<RawSample> after(rig.samples.begin() + static_cast<std::ptrdiff_t>(before),
                               rig.samples.end());
  EXPECT_TRUE(testing::contiguous(after));
  EXPECT_NEAR(static_cast<double>(after.size()), 1000.0, 25.0);
}

TEST(Mpu6050Fifo, SamplesCarryThePhysicsAtTheirTime) {
  // A ramp on x: each sample's value matches its own time stamp to within one period.
  auto ramp = [](std::int64_t t_ns) {
    PhysicsSample s;
    s.accel_g = {static_cast<double>(t_ns % (10 * kS)) * 1e-10, 0.0, 1.0};  // 0.1 g/s
    return s;
  };
  Rig rig({.rate_hz = 500, .stuck_timeout_ns = 0}, {}, ramp);
  ASSERT_TRUE(rig.start());
  rig.run_for(2 * kS);
  ASSERT_GT(rig.samples.size(), 900u);
  for (const auto& s : rig.samples) {
    const double expected = static_cast<double>(s.t_ns % (10 * kS)) * 1e-10;
    // The time stamp is within one sample period of the chip's own sample time.
    EXPECT_NEAR(accel_g(s, 0), expected,
                1e-10 * static_cast<double>(rig.driver.sample_period_ns()) + 1e-4);
  }
}

}  // namespace
}  // namespace accelcal::sensor
