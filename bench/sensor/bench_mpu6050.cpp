// Cost per sample of the MPU6050 driver's sample path (poll in READ state).
//   bench_sensor --benchmark_counters_tabular=true
// Driver+SimChip: the whole loop on a virtual clock at 1 kHz (what `read --sim` and the daemon's
// simulated source spend). Driver alone: a bus that answers FIFO_COUNT with a full batch of
// canned frames, so only the driver's transfers, parsing and bookkeeping are timed; the
// transfer time of a real bus (about 1 ms per 28-byte block at 400 kHz) comes on top.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "sensor/clock.hpp"
#include "sensor/mpu6050.hpp"
#include "sensor/mpu6050_registers.hpp"
#include "sensor/raw_sample.hpp"
#include "sensor/sim_chip.hpp"

namespace {

using namespace accelcal::sensor;
namespace mr = accelcal::sensor::mpu6050;

PhysicsSource noisy() {
  return [](std::int64_t t_ns) {
    const double t = static_cast<double>(t_ns) * 1e-9;
    PhysicsSample s;
    s.accel_g = {0.01 * std::sin(40 * t), 0.01 * std::cos(55 * t), 1.0};
    return s;
  };
}

void BM_DriverAndSimChip1kHz(benchmark::State& state) {
  const bool gyro = state.range(0) != 0;
  VirtualClock clock(1'000'000'000);
  SimChip chip(clock.source(), noisy());
  Mpu6050 driver(chip, {.rate_hz = 1000, .fifo_gyro = gyro});
  std::vector<RawSample> out;
  out.reserve(driver.max_samples_per_poll());
  while (!driver.streaming()) {
    clock.set(std::max(clock.now_ns(), driver.next_poll_ns()));
    driver.poll(out, clock.now_ns());
  }
  std::uint64_t samples = 0;
  for (auto _ : state) {
    clock.set(driver.next_poll_ns());
    out.clear();
    driver.poll(out, clock.now_ns());
    samples += out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["samples_per_poll"] =
      benchmark::Counter(static_cast<double>(samples) / static_cast<double>(state.iterations()));
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(samples), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
}
BENCHMARK(BM_DriverAndSimChip1kHz)->Arg(0)->Arg(1)->ArgName("gyro");

// Answers every FIFO poll with `frames` frames of changing data; nothing else costs time.
class CannedFifoBus final : public I2cBus {
 public:
  CannedFifoBus(std::size_t frame_bytes, std::size_t frames)
      : frame_bytes_(frame_bytes), frames_(frames) {}
  const std::string& name() const override { return name_; }
  int probe(std::uint8_t) noexcept override { return 0; }
  // Registers are plain storage (so configuring reads back what was written).
  int read_byte(std::uint8_t, std::uint8_t reg, std::uint8_t& value) noexcept override {
    value = reg == mr::WHO_AM_I ? mr::kWhoAmIValue : regs_[reg];
    return 0;
  }
  int write_byte(std::uint8_t, std::uint8_t reg, std::uint8_t value) noexcept override {
    regs_[reg] = value;
    if (reg == mr::PWR_MGMT_1)  // the reset bits clear themselves
      regs_[reg] = static_cast<std::uint8_t>(value & ~mr::pwr_mgmt_1::DEVICE_RESET);
    if (reg == mr::USER_CTRL)
      regs_[reg] = static_cast<std::uint8_t>(value & ~mr::user_ctrl::FIFO_RESET);
    return 0;
  }
  int read_block(std::uint8_t, std::uint8_t reg, std::span<std::uint8_t> out) noexcept override {
    if (reg == mr::FIFO_COUNTH) {
      const std::size_t bytes = frames_ * frame_bytes_;
      out[0] = static_cast<std::uint8_t>(bytes >> 8);
      out[1] = static_cast<std::uint8_t>(bytes & 0xFF);
      return 0;
    }
    for (auto& b : out)
      b = static_cast<std::uint8_t>(++counter_);
    return 0;
  }

 private:
  std::string name_ = "canned";
  std::size_t frame_bytes_;
  std::size_t frames_;
  std::uint8_t counter_ = 0;
  std::array<std::uint8_t, 256> regs_{};
};

void BM_DriverAloneFifoDrain(benchmark::State& state) {
  const auto frames = static_cast<std::size_t>(state.range(0));
  CannedFifoBus bus(8, frames);
  // The canned bus does not model the chip, so skip the start-up and the re-checks.
  Mpu6050 driver(bus, {.rate_hz = 1000,
                       .register_check_interval_ns = 0,
                       .data_timeout_ns = 0,
                       .stuck_timeout_ns = 0});
  std::vector<RawSample> out;
  out.reserve(driver.max_samples_per_poll());
  std::int64_t now = 0;
  while (!driver.streaming() && now < 10'000'000'000) {
    now = std::max(now, driver.next_poll_ns());
    driver.poll(out, now);
  }
  if (!driver.streaming()) {
    state.SkipWithError("driver did not start on the canned bus");
    return;
  }
  for (auto _ : state) {
    now += driver.poll_interval_ns();
    out.clear();
    driver.poll(out, now);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames));
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(frames),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DriverAloneFifoDrain)->Arg(1)->Arg(10)->Arg(100);

void BM_ToSample(benchmark::State& state) {
  RawSample s;
  s.accel_counts = {123, -4567, 16000};
  s.temp_counts = -1200;
  for (auto _ : state) {
    s.accel_counts[0] = static_cast<std::int16_t>(s.accel_counts[0] + 1);
    benchmark::DoNotOptimize(to_sample(s));
  }
}
BENCHMARK(BM_ToSample);

}  // namespace

BENCHMARK_MAIN();
