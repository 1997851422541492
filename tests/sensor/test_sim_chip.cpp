// The simulated chip on its own, at the register level: what the datasheet says a real MPU6050
// does, so that the driver tests mean something.
#include <gtest/gtest.h>

#include <cerrno>

#include "sensor/mpu6050_registers.hpp"
#include "sensor/sim_chip.hpp"
#include "sensor_test_support.hpp"

namespace accelcal::sensor {
namespace {

namespace mr = mpu6050;
using testing::kMs;

struct ChipRig {
  VirtualClock clock{0};
  SimChip chip{clock.source(), testing::wiggling_physics()};
  std::uint8_t read(std::uint8_t reg) {
    std::uint8_t v = 0;
    EXPECT_EQ(chip.read_byte(0x68, reg, v), 0);
    return v;
  }
  void write(std::uint8_t reg, std::uint8_t v) { EXPECT_EQ(chip.write_byte(0x68, reg, v), 0); }
  int fifo_count() {
    std::array<std::uint8_t, 2> c{};
    EXPECT_EQ(chip.read_block(0x68, mr::FIFO_COUNTH, c), 0);
    return c[0] << 8 | c[1];
  }
};

TEST(SimChip, PowerOnDefaults) {
  ChipRig r;
  for (int reg = 0; reg < 0x76; ++reg) {
    const auto u = static_cast<std::uint8_t>(reg);
    const std::uint8_t expected = u == mr::PWR_MGMT_1 ? 0x40 : u == mr::WHO_AM_I ? 0x68 : 0x00;
    EXPECT_EQ(r.read(u), expected) << reg;
  }
  EXPECT_TRUE(r.chip.sleeping());
}

TEST(SimChip, OtherAddressesAreNotAcknowledged) {
  ChipRig r;
  std::uint8_t v = 0;
  EXPECT_EQ(r.chip.read_byte(0x69, mr::WHO_AM_I, v), ENXIO);
  EXPECT_EQ(r.chip.probe(0x69), ENXIO);
  EXPECT_EQ(r.chip.probe(0x68), 0);
}

TEST(SimChip, SleepsUntilWokenThenSamplesAtTheConfiguredRate) {
  ChipRig r;
  r.clock.advance(100 * kMs);
  r.read(mr::INT_STATUS);
  EXPECT_EQ(r.chip.stats().samples_generated, 0u);
  r.write(mr::CONFIG, 1);      // DLPF on: 1 kHz base
  r.write(mr::SMPLRT_DIV, 9);  // 100 Hz
  r.write(mr::PWR_MGMT_1, mr::pwr_mgmt_1::CLKSEL_PLL_XGYRO);
  r.clock.advance(1000 * kMs);
  r.read(mr::INT_STATUS);
  EXPECT_NEAR(static_cast<double>(r.chip.stats().samples_generated), 100.0, 1.0);
  r.write(mr::CONFIG, 0);  // DLPF off: 8 kHz base, 800 Hz with the same divider
  EXPECT_EQ(r.chip.sample_period_ns(), 1'250'000);
}

TEST(SimChip, DataReadyIsSetPerSampleAndClearedByReading) {
  ChipRig r;
  r.write(mr::INT_ENABLE, mr::int_enable::DATA_RDY_EN);
  r.write(mr::CONFIG, 1);
  r.write(mr::PWR_MGMT_1, 1);
  r.clock.advance(5 * kMs);
  EXPECT_EQ(r.read(mr::INT_STATUS) & mr::int_status::DATA_RDY_INT, mr::int_status::DATA_RDY_INT);
  EXPECT_EQ(r.read(mr::INT_STATUS), 0);  // cleared by the first read, no new sample yet
}

TEST(SimChip, FifoOverflowOverwritesOldestAndFlags) {
  ChipRig r;
  r.write(mr::CONFIG, 1);
  r.write(mr::INT_ENABLE, mr::int_enable::FIFO_OFLOW_EN);
  r.write(mr::FIFO_EN, mr::fifo_en::ACCEL_FIFO_EN | mr::fifo_en::TEMP_FIFO_EN);
  r.write(mr::USER_CTRL, mr::user_ctrl::FIFO_EN);
  r.write(mr::PWR_MGMT_1, 1);
  r.clock.advance(50 * kMs + 1);  // 50 samples x 8 bytes
  EXPECT_EQ(r.fifo_count(), 400);
  EXPECT_EQ(r.read(mr::INT_STATUS) & mr::int_status::FIFO_OFLOW_INT, 0);
  r.clock.advance(200 * kMs);  // 250 x 8 = 2000 bytes > 1024
  EXPECT_EQ(r.fifo_count(), 1024);
  EXPECT_NE(r.read(mr::INT_STATUS) & mr::int_status::FIFO_OFLOW_INT, 0);
  EXPECT_GT(r.chip.stats().fifo_overflows, 0u);
  r.write(mr::USER_CTRL, mr::user_ctrl::FIFO_EN | mr::user_ctrl::FIFO_RESET);
  EXPECT_EQ(r.fifo_count(), 0);
  EXPECT_EQ(r.read(mr::USER_CTRL), mr::user_ctrl::FIFO_EN);  // FIFO_RESET clears itself
}

TEST(SimChip, FifoReadsDoNotAutoIncrementAndMatchTheDataRegisters) {
  ChipRig r;
  r.write(mr::CONFIG, 1);
  r.write(mr::FIFO_EN, mr::fifo_en::ACCEL_FIFO_EN | mr::fifo_en::TEMP_FIFO_EN);
  r.write(mr::USER_CTRL, mr::user_ctrl::FIFO_EN);
  r.write(mr::PWR_MGMT_1, 1);
  r.clock.advance(1 * kMs);  // exactly one sample due
  std::array<std::uint8_t, 8> frame{};
  ASSERT_EQ(r.chip.read_block(0x68, mr::FIFO_R_W, frame), 0);
  for (std::size_t i = 0; i < frame.size(); ++i)
    EXPECT_EQ(frame[i], r.chip.peek(static_cast<std::uint8_t>(mr::ACCEL_XOUT_H + i))) << i;
  EXPECT_EQ(r.fifo_count(), 0);
}

TEST(SimChip, DeviceResetNacksBrieflyThenRestoresDefaults) {
  ChipRig r;
  r.write(mr::SMPLRT_DIV, 7);
  r.write(mr::PWR_MGMT_1, mr::pwr_mgmt_1::DEVICE_RESET);
  std::uint8_t v = 0;
  EXPECT_EQ(r.chip.read_byte(0x68, mr::WHO_AM_I, v), ENXIO);
  r.clock.advance(10 * kMs);
  EXPECT_EQ(r.read(mr::SMPLRT_DIV), 0);
  EXPECT_EQ(r.read(mr::PWR_MGMT_1), mr::kPwrMgmt1Reset);
}

TEST(SimChip, InjectedFaultsFailExactlyTheRequestedTransfers) {
  ChipRig r;
  r.chip.fail_next_transfers(2, EIO);
  std::uint8_t v = 0;
  EXPECT_EQ(r.chip.read_byte(0x68, mr::WHO_AM_I, v), EIO);
  EXPECT_EQ(r.chip.write_byte(0x68, mr::SMPLRT_DIV, 3), EIO);
  EXPECT_EQ(r.read(mr::SMPLRT_DIV), 0);  // the failed write had no effect
  EXPECT_EQ(r.chip.stats().failed_transfers, 2u);
  r.chip.disconnect();
  EXPECT_EQ(r.chip.probe(0x68), ENXIO);
  r.chip.reconnect(false);
  EXPECT_EQ(r.chip.probe(0x68), 0);
}

TEST(SimChip, BlockReadsAreLimitedToSmbusSize) {
  ChipRig r;
  std::array<std::uint8_t, 33> too_long{};
  EXPECT_EQ(r.chip.read_block(0x68, mr::ACCEL_XOUT_H, too_long), EINVAL);
}

}  // namespace
}  // namespace accelcal::sensor
