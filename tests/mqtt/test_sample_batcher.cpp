// Batches keep every sample in order; means summarise a period; tilt from the acceleration.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "sample_batcher.hpp"

namespace accelcal::mqtt {
namespace {

protocol::Sample sample(std::uint64_t seq, protocol::Vector3 acc) {
  protocol::Sample s;
  s.seq = seq;
  s.t_mono_ns = static_cast<std::int64_t>(seq) * 1000000 + 5;
  s.time_unix_s = 1.8e9 + static_cast<double>(seq) * 1e-3;
  s.acc_mps2 = acc;
  s.calibrated = true;
  return s;
}

TEST(SampleBatcher, BatchHoldsEverySampleAndGoesOutWhenFull) {
  SampleBatcher b(BatchMode::kBatch, 3);
  EXPECT_FALSE(b.add(sample(10, {0, 0, 9.8})));
  EXPECT_FALSE(b.add(sample(11, {0, 0, 9.6})));
  auto full = b.add(sample(12, {0, 0, 10.0}));
  ASSERT_TRUE(full);
  EXPECT_EQ(full->samples, 3u);
  const auto j = nlohmann::json::parse(full->payload);
  EXPECT_EQ(j.at("first_seq"), 10);
  EXPECT_EQ(j.at("count"), 3);
  ASSERT_EQ(j.at("samples").size(), 3u);
  EXPECT_EQ(j.at("samples")[2][0], 12);
  EXPECT_DOUBLE_EQ(j.at("samples")[2][1].get<double>(), 0.012000005);
  EXPECT_DOUBLE_EQ(j.at("samples")[1][4].get<double>(), 9.6);
  EXPECT_NEAR(j.at("mean")[2].get<double>(), 9.8, 1e-9);
  EXPECT_NEAR(j.at("tilt_deg").get<double>(), 0.0, 1e-9);
  EXPECT_EQ(b.pending(), 0u);
  EXPECT_FALSE(b.flush());  // nothing since
  b.add(sample(13, {1, 0, 0}));
  auto rest = b.flush();
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->samples, 1u);
}

TEST(SampleBatcher, MeanSummarisesThePeriod) {
  SampleBatcher b(BatchMode::kMean, 1);
  for (std::uint64_t i = 0; i < 100; ++i)
    EXPECT_FALSE(b.add(sample(i, {i % 2 == 0 ? 1.0 : -1.0, 0.0, 9.0})));
  auto m = b.flush();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->samples, 100u);
  const auto j = nlohmann::json::parse(m->payload);
  EXPECT_EQ(j.at("first_seq"), 0);
  EXPECT_EQ(j.at("last_seq"), 99);
  EXPECT_NEAR(j.at("mean")[0].get<double>(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(j.at("min")[0].get<double>(), -1.0);
  EXPECT_DOUBLE_EQ(j.at("max")[0].get<double>(), 1.0);
}

// With the gyro on (ACS2 records from a 1.6 daemon), batch rows gain the corrected rate and
// both modes a gyro_mean; without it nothing changes (rows of 5, no gyro_mean).
TEST(SampleBatcher, TheGyroGoesIntoRowsAndMeans) {
  auto with_gyro = [](std::uint64_t seq, double wz) {
    protocol::Sample s = sample(seq, {0, 0, 9.8});
    s.gyro_rad_s = protocol::Vector3{0.01, -0.02, wz};
    return s;
  };
  SampleBatcher batch(BatchMode::kBatch, 2);
  EXPECT_FALSE(batch.add(with_gyro(1, 0.5)));
  const auto full = batch.add(with_gyro(2, 1.5));
  ASSERT_TRUE(full);
  const auto j = nlohmann::json::parse(full->payload);
  ASSERT_EQ(j.at("samples")[1].size(), 8u);
  EXPECT_DOUBLE_EQ(j.at("samples")[1][7].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j.at("samples")[0][6].get<double>(), -0.02);
  EXPECT_NEAR(j.at("gyro_mean")[2].get<double>(), 1.0, 1e-9);
  batch.add(sample(3, {0, 0, 9.8}));  // no gyro
  const auto plain = nlohmann::json::parse(batch.flush()->payload);
  EXPECT_EQ(plain.at("samples")[0].size(), 5u);
  EXPECT_FALSE(plain.contains("gyro_mean")) << "the previous batch's sums were reset";

  SampleBatcher mean(BatchMode::kMean, 1);
  for (std::uint64_t i = 0; i < 10; ++i)
    mean.add(with_gyro(i, static_cast<double>(i)));
  const auto m = nlohmann::json::parse(mean.flush()->payload);
  EXPECT_NEAR(m.at("gyro_mean")[2].get<double>(), 4.5, 1e-9);
  EXPECT_NEAR(m.at("gyro_mean")[0].get<double>(), 0.01, 1e-9);
}

TEST(SampleBatcher, TiltFromTheAccelerationVector) {
  EXPECT_NEAR(tilt_of({0, 0, 9.8}).tilt_deg, 0.0, 1e-9);
  EXPECT_NEAR(tilt_of({9.8, 0, 0}).tilt_deg, 90.0, 1e-9);
  EXPECT_NEAR(tilt_of({9.8, 0, 0}).pitch_deg, -90.0, 1e-9);
  EXPECT_NEAR(tilt_of({0, 1, 1}).roll_deg, 45.0, 1e-9);
  EXPECT_NEAR(tilt_of({0, 0, -9.8}).tilt_deg, 180.0, 1e-9);
}

}  // namespace
}  // namespace accelcal::mqtt
