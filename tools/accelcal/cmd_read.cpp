// `accelcal read`: stream samples from an MPU6050 (or the simulated chip with --sim) and print
// or record them as the CSV `accelcal solve` reads (t_s,ax,ay,az,temp_c; t in seconds of
// CLOCK_MONOTONIC, acceleration in g). Driver counters go to stderr at the end.
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "accelcal/error.hpp"
#include "command.hpp"
#include "io/sample_writer.hpp"
#include "sensor/clock.hpp"
#include "sensor/linux_i2c_bus.hpp"
#include "sensor/mpu6050.hpp"
#include "sensor/sim_chip.hpp"
#include "sensor/sim_physics.hpp"
#include "sim/operator.hpp"
#include "sim/script.hpp"
#include "sim/sensor_model.hpp"

namespace accelcal::tool {
namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) {
  g_interrupted = true;
}

struct ReadOptions {
  std::string bus = "/dev/i2c-1";
  std::string address = "0x68";
  int rate_hz = 100;
  int range_g = 2;
  long long count = 0;  // 0: until Ctrl-C
  std::string csv;
  bool sim = false;
  bool no_fifo = false;
  std::uint64_t seed = 1;
};

std::uint8_t parse_address(const std::string& text) {
  std::size_t used = 0;
  unsigned long value = 0;
  try {
    value = std::stoul(text, &used, 0);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || value > 0x77)
    throw Error("--address", "'" + text + "' is not a 7-bit I2C address (e.g. 0x68 or 0x69)");
  return static_cast<std::uint8_t>(value);
}

void sleep_until(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

std::unique_ptr<sensor::I2cBus> open_bus(const ReadOptions& o, std::uint8_t address) {
  if (!o.sim)
    return std::make_unique<sensor::LinuxI2cBus>(o.bus);
  // A hand-held sensor turned through random poses, with a random MPU6050-like true error.
  sim::OperatorScript script;
  script.poses = sim::random_poses(12, o.seed);
  script.motion = sim::MotionOptions::hand_held();
  script.seed = o.seed;
  auto op = std::make_shared<sim::Operator>(script);
  sim::SensorModelOptions model_options;
  model_options.quantize = false;
  model_options.saturate = false;
  sim::SensorModel model(sim::random_mpu6050_error(o.seed), model_options);
  const std::int64_t t0 = sensor::monotonic_now_ns();
  return std::make_unique<sensor::SimChip>(
      sensor::monotonic_now_ns,
      sensor::sim_physics(op, std::move(model), {.t0_ns = t0, .noise_seed = o.seed}),
      sensor::SimChipOptions{.address = address});
}

int run_read(const ReadOptions& o) {
  const std::uint8_t address = parse_address(o.address);
  auto bus = open_bus(o, address);
  sensor::Mpu6050Config config;
  config.address = address;
  config.rate_hz = o.rate_hz;
  config.accel_range_g = o.range_g;
  config.use_fifo = !o.no_fifo;
  sensor::Mpu6050 imu(*bus, config);
  imu.probe();

  std::ofstream file;
  if (!o.csv.empty()) {
    file.open(o.csv);
    if (!file)
      throw SystemError(o.csv, "cannot write", errno);
  }
  std::ostream& out = o.csv.empty() ? std::cout : file;
  io::SampleWriter writer(
      out, {.with_temperature = true,
            .units = InputUnits::kG,
            .comment = fmt::format("accelcal read: {} address 0x{:02x}, {:.4g} Hz, +-{} g",
                                   bus->name(), address, imu.sample_rate_hz(), o.range_g)});

  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  std::vector<sensor::RawSample> batch;
  batch.reserve(imu.max_samples_per_poll());
  const std::int64_t start = sensor::monotonic_now_ns();
  long long written = 0;
  while (!g_interrupted && (o.count == 0 || written < o.count)) {
    const std::int64_t now = sensor::monotonic_now_ns();
    batch.clear();
    imu.poll(batch, now);
    for (const auto& s : batch) {
      if (o.count != 0 && written >= o.count)
        break;
      writer.write(sensor::to_sample(s));
      ++written;
    }
    if (!imu.streaming() && imu.counters().samples == 0 && now - start > 3'000'000'000) {
      throw Error(fmt::format("{} address 0x{:02x}", bus->name(), address),
                  "the MPU6050 did not start streaming within 3 s (state " +
                      std::string(sensor::to_string(imu.state())) + "): " + imu.last_failure());
    }
    sleep_until(imu.next_poll_ns());
  }
  writer.flush();
  const auto& c = imu.counters();
  fmt::print(stderr,
             "read {} samples at {:.4g} Hz: {} bad transfers, {} FIFO overflows, {} dropped, {} "
             "resets, {} register mismatches\n",
             written, imu.sample_rate_hz(), c.bad_transfers, c.fifo_overflows, c.dropped_samples,
             c.resets, c.register_mismatches);
  if (const auto* chip = dynamic_cast<const sensor::SimChip*>(bus.get()))
    fmt::print(stderr, "simulated chip: {} samples made, {} FIFO overflows\n",
               chip->stats().samples_generated, chip->stats().fifo_overflows);
  return kExitOk;
}

const bool registered = register_command(Command{
    "read", "Stream MPU6050 samples (or the simulated chip) as CSV t_s,ax,ay,az,temp_c in g",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<ReadOptions>();
      sub.add_option("--bus", o->bus, "I2C bus device")->capture_default_str();
      sub.add_option("--address", o->address, "7-bit address: 0x68 (AD0 low) or 0x69 (AD0 high)")
          ->capture_default_str();
      sub.add_option("--rate", o->rate_hz, "sample rate in Hz (4..1000)")
          ->capture_default_str()
          ->check(CLI::Range(4, 1000));
      sub.add_option("--range", o->range_g, "accelerometer full scale in g")
          ->capture_default_str()
          ->check(CLI::IsMember({2, 4, 8, 16}));
      sub.add_option("--count", o->count, "samples to read (0: until Ctrl-C)")
          ->capture_default_str();
      sub.add_option("--csv", o->csv, "write to this file instead of standard output");
      sub.add_flag("--sim", o->sim, "read the simulated MPU6050 (random poses, random true error)");
      sub.add_option("--seed", o->seed, "seed of the simulated session")->capture_default_str();
      sub.add_flag("--no-fifo", o->no_fifo,
                   "register mode: one 15-byte read per sample instead of the FIFO");
      return [o] { return run_read(*o); };
    }});

}  // namespace
}  // namespace accelcal::tool
