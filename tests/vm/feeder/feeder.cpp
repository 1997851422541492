// accelcal_vm_feeder: plays an MPU6050 on i2c-stub inside the test VM. i2c-stub is a plain
// register file, so the feeder runs the project's register-level SimChip (lib/sensor) with the
// simulated operator and sensor error (lib/sim) and mirrors it through /dev/i2c-N:
//   - configuration registers the daemon writes are passed to the SimChip (resets, ranges,
//     sample rate take effect there), and what the SimChip makes of them (self-clearing reset
//     bits, defaults after DEVICE_RESET) is written back;
//   - every new sample is written as one 15-byte block from INT_STATUS (DATA_RDY set), atomic
//     against the daemon's block read.
// With --data-ready (a gpio-sim line's sysfs `pull` file) each new sample also pulses that
// line high and low again, as the chip's INT pin does (active high, INT_PIN_CFG defaults).
// Signals: SIGUSR1 starts the operator's poses; SIGUSR2 makes the chip vanish (every register
// 0, WHO_AM_I included, as a bus without the chip reads) and, sent again, come back at its
// power-on defaults; SIGTERM stops. The true error is written to --truth as calibration JSON.
#include <signal.h>
#include <time.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <unistd.h>
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "io/calibration_json.hpp"
#include "sensor/mpu6050_registers.hpp"
#include "sensor/sim_chip.hpp"
#include "sensor/sim_physics.hpp"
#include "sim/script.hpp"
#include "sim/sensor_model.hpp"
#include "stub_bus.hpp"

namespace {

using namespace accelcal;

volatile std::sig_atomic_t g_start = 0;
volatile std::sig_atomic_t g_toggle_lost = 0;
volatile std::sig_atomic_t g_stop = 0;

void on_signal(int sig) {
  if (sig == SIGUSR1)
    g_start = 1;
  else if (sig == SIGUSR2)
    g_toggle_lost = 1;
  else
    g_stop = 1;
}

// Registers the driver configures (written by the daemon, interpreted by the SimChip).
constexpr std::array<std::uint8_t, 11> kMirrored{0x19, 0x1A, 0x1B, 0x1C, 0x23, 0x37,
                                                 0x38, 0x68, 0x6A, 0x6B, 0x6C};
constexpr std::array<std::pair<std::uint8_t, std::size_t>, 2> kMirroredRanges{
    {{0x19, 0x38 - 0x19 + 1}, {0x68, 0x6C - 0x68 + 1}}};
constexpr std::uint8_t kIntStatus = 0x3A;
constexpr std::uint8_t kWhoAmI = 0x75;
constexpr std::size_t kDataBytes = 15;  // INT_STATUS, ACCEL x/y/z, TEMP, GYRO x/y/z

struct Options {
  std::string bus = "/dev/i2c-0";
  int address = 0x68;
  std::uint64_t seed = 7;
  int poses = 12;
  double hold_s = 3.0;
  double turn_s = 1.5;
  double noise_g = 0.0035;
  double tick_ms = 10.0;
  std::string truth_path;
  std::string data_ready_path;
};

// The data-ready output: a gpio-sim input line driven through its sysfs `pull` attribute.
class DataReadyPin {
 public:
  explicit DataReadyPin(const std::string& path) {
    if (path.empty())
      return;
    fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0)
      throw std::runtime_error(fmt::format("--data-ready {}: {}", path, std::strerror(errno)));
  }
  DataReadyPin(const DataReadyPin&) = delete;
  DataReadyPin& operator=(const DataReadyPin&) = delete;
  ~DataReadyPin() {
    if (fd_ >= 0)
      ::close(fd_);
  }

  // A rising edge (the daemon reads on it), then low again for the next one.
  void pulse() {
    if (fd_ < 0)
      return;
    set("pull-up");
    set("pull-down");
  }

 private:
  void set(std::string_view level) {
    if (::pwrite(fd_, level.data(), level.size(), 0) < 0 && !reported_) {
      reported_ = true;
      fmt::print(stderr, "feeder: data-ready line: {}\n", std::strerror(errno));
    }
  }

  int fd_ = -1;
  bool reported_ = false;
};

std::shared_ptr<sim::Operator> resting_operator() {
  sim::OperatorScript script;
  script.poses = {sim::Pose{Eigen::Vector3d::UnitZ(), 1e7, 0.0}};
  return std::make_shared<sim::Operator>(script);
}

std::shared_ptr<sim::Operator> turning_operator(const Options& o) {
  sim::OperatorScript script;
  script.poses = {sim::Pose{Eigen::Vector3d::UnitZ(), o.hold_s, 0.0}};
  for (const sim::Pose& p :
       sim::random_poses(static_cast<std::size_t>(o.poses), o.seed, o.hold_s, o.turn_s))
    script.poses.push_back(p);
  // Rest in the last pose afterwards, so the stream stays still and plausible.
  script.poses.push_back(sim::Pose{script.poses.back().up_sensor, 1e7, o.turn_s});
  script.seed = o.seed;
  return std::make_shared<sim::Operator>(script);
}

class Feeder {
 public:
  explicit Feeder(const Options& o)
      : options_(o),
        truth_(sim::random_mpu6050_error(o.seed)),
        chip_(sensor::monotonic_now_ns, physics(resting_operator()),
              {.bus_name = o.bus, .address = static_cast<std::uint8_t>(o.address)}),
        data_ready_(o.data_ready_path) {
    last_.fill(-1);
  }

  const Calibration& truth() const { return truth_; }

  void start_motion() {
    turning_ = turning_operator(options_);
    turning_t0_ns_ = sensor::monotonic_now_ns();
    chip_.set_physics(physics(turning_));
    say("operator starts turning through {} poses", options_.poses);
  }

  // Says once when the last scripted pose has been held (the scenario then finishes).
  void report_progress() {
    if (!turning_ || announced_done_)
      return;
    const double t_s = static_cast<double>(sensor::monotonic_now_ns() - turning_t0_ns_) * 1e-9;
    // The final resting pose is held "forever": done = past the holds before it.
    if (t_s >= done_after_s()) {
      announced_done_ = true;
      say("operator has held all {} poses", options_.poses);
    }
  }

  void toggle_lost() {
    lost_ = !lost_;
    if (lost_) {
      chip_.disconnect();
      blank_stub();
      say("chip gone: every register reads 0");
    } else {
      chip_.reconnect(/*power_cycled=*/true);
      blank_stub();
      last_.fill(0);  // the stub now holds zeros: mirror from there
      publish_identity();
      say("chip back at its power-on defaults");
    }
  }

  // One pass: make sure the bus is there, mirror configuration, publish new data.
  void tick() {
    if (!stub_.is_open() && !reopen())
      return;
    if (lost_)
      return;
    // Two block reads cover every mirrored register (few transfers: TCG is slow).
    std::array<std::uint8_t, 256> regs{};
    for (const auto& [first, count] : kMirroredRanges) {
      const int r = stub_.read_block(first, std::span(regs.data() + first, count));
      if (r < 0)
        return bus_failed(r);
    }
    for (std::uint8_t reg : kMirrored) {
      const int v = regs[reg];
      if (v != last_[reg]) {
        if (chip_.write_byte(chip_.options().address, reg, static_cast<std::uint8_t>(v)) != 0)
          continue;  // the SimChip NACKs while resetting: retried on the next tick
        last_[reg] = v;
      }
    }
    (void)chip_.probe(chip_.options().address);  // advances the chip's sampling to now
    for (std::uint8_t reg : kMirrored) {
      const int s = chip_.peek(reg);
      if (s != last_[reg]) {
        if (const int r = stub_.write_byte(reg, static_cast<std::uint8_t>(s)); r < 0)
          return bus_failed(r);
        last_[reg] = s;
      }
    }
    const std::uint64_t produced = chip_.stats().samples_generated;
    if (produced != published_) {
      std::array<std::uint8_t, kDataBytes> data{};
      for (std::size_t i = 0; i < kDataBytes; ++i)
        data[i] = chip_.peek(static_cast<std::uint8_t>(kIntStatus + i));
      data[0] |= sensor::mpu6050::int_status::DATA_RDY_INT;
      if (const int r = stub_.write_block(kIntStatus, data); r < 0)
        return bus_failed(r);
      published_ = produced;
      data_ready_.pulse();
    }
  }

 private:
  sensor::PhysicsSource physics(std::shared_ptr<sim::Operator> op) const {
    sim::SensorModelOptions model_options;
    model_options.noise_g = options_.noise_g;
    model_options.quantize = false;
    model_options.saturate = false;
    return sensor::sim_physics(std::move(op), sim::SensorModel(truth_, model_options),
                               {.t0_ns = sensor::monotonic_now_ns(), .noise_seed = options_.seed});
  }

  template <typename... Args>
  void say(fmt::format_string<Args...> f, Args&&... args) const {
    fmt::print("feeder: {}\n", fmt::format(f, std::forward<Args>(args)...));
    std::fflush(stdout);
  }

  bool reopen() {
    if (stub_.open(options_.bus, static_cast<std::uint8_t>(options_.address)) < 0)
      return false;
    // A fresh i2c-stub holds zeros; a real chip answers WHO_AM_I and starts asleep.
    last_.fill(0);
    chip_.reconnect(/*power_cycled=*/true);
    publish_identity();
    say("{} open: playing an MPU6050 at 0x{:02x}", options_.bus, options_.address);
    return true;
  }

  void publish_identity() { (void)stub_.write_byte(kWhoAmI, chip_.peek(kWhoAmI)); }

  void blank_stub() {
    std::array<std::uint8_t, 16> zeros{};
    for (unsigned reg = 0; reg <= kWhoAmI; reg += zeros.size())
      (void)stub_.write_block(static_cast<std::uint8_t>(reg), zeros);
  }

  void bus_failed(int err) {
    say("{} failed ({}): waiting for it to come back", options_.bus, std::strerror(-err));
    stub_.close();
  }

  double done_after_s() const {
    return options_.hold_s + options_.poses * (options_.turn_s + options_.hold_s) + options_.turn_s;
  }

  Options options_;
  std::shared_ptr<sim::Operator> turning_;
  std::int64_t turning_t0_ns_ = 0;
  bool announced_done_ = false;
  Calibration truth_;
  sensor::SimChip chip_;
  vmtest::StubBus stub_;
  std::array<int, 256> last_{};
  std::uint64_t published_ = 0;
  bool lost_ = false;
  DataReadyPin data_ready_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Play an MPU6050 on i2c-stub for the QEMU tests"};
  app.add_option("--bus", o.bus);
  app.add_option("--address", o.address);
  app.add_option("--seed", o.seed, "true error, poses and noise");
  app.add_option("--poses", o.poses, "poses after SIGUSR1 (random directions)");
  app.add_option("--hold", o.hold_s, "seconds held still in each pose");
  app.add_option("--turn", o.turn_s, "seconds of each turn");
  app.add_option("--noise-g", o.noise_g, "white noise per sample per axis (g)");
  app.add_option("--tick-ms", o.tick_ms, "mirror period");
  app.add_option("--truth", o.truth_path, "write the true calibration (JSON) here");
  app.add_option("--data-ready", o.data_ready_path,
                 "pulse this gpio-sim line's sysfs pull file on each sample");
  CLI11_PARSE(app, argc, argv);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  for (int sig : {SIGUSR1, SIGUSR2, SIGTERM, SIGINT})
    ::sigaction(sig, &sa, nullptr);

  try {
    Feeder feeder(o);
    if (!o.truth_path.empty()) {
      std::ofstream(o.truth_path) << io::calibration_to_text(feeder.truth()) << "\n";
    }
    const long tick_ns = static_cast<long>(o.tick_ms * 1e6);
    timespec next{};
    ::clock_gettime(CLOCK_MONOTONIC, &next);
    while (!g_stop) {
      if (g_start) {
        g_start = 0;
        feeder.start_motion();
      }
      if (g_toggle_lost) {
        g_toggle_lost = 0;
        feeder.toggle_lost();
      }
      feeder.tick();
      feeder.report_progress();
      next.tv_nsec += tick_ns;
      while (next.tv_nsec >= 1'000'000'000) {
        next.tv_nsec -= 1'000'000'000;
        ++next.tv_sec;
      }
      // Behind schedule (a slow guest): skip ahead rather than spin and starve the daemon.
      timespec now{};
      ::clock_gettime(CLOCK_MONOTONIC, &now);
      if (now.tv_sec > next.tv_sec || (now.tv_sec == next.tv_sec && now.tv_nsec > next.tv_nsec))
        next = now;
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "accelcal_vm_feeder: {}\n", e.what());
    return 1;
  }
  return 0;
}
