// tools/python/accelcal_client.py (the stdlib-only example) against the real daemon: it must
// keep working as the protocol grows.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/run_program.hpp"
#include "daemon_process.hpp"

namespace accelcal::test {
namespace {

const std::filesystem::path kPython = "/usr/bin/python3";
const std::filesystem::path kClient =
    std::filesystem::path(ACCELCAL_SOURCE_DIR) / "tools/python/accelcal_client.py";

// One line the client prints for a sample:
// "seq t_mono ax ay az m/s^2 |a| N [gyro gx gy gz rad/s] [(uncalibrated)]".
struct PrintedSample {
  unsigned long long seq = 0;
  double magnitude = 0.0;
  bool uncalibrated = false;
  std::optional<std::array<double, 3>> gyro;
};

std::vector<PrintedSample> printed_samples(const std::string& out) {
  std::vector<PrintedSample> samples;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    const auto bar = line.find("|a| ");
    EXPECT_NE(bar, std::string::npos) << "not a sample line: " << line;
    if (bar == std::string::npos)
      continue;
    PrintedSample s{std::stoull(line), std::stod(line.substr(bar + 4)),
                    line.find("(uncalibrated)") != std::string::npos, std::nullopt};
    if (const auto g = line.find("gyro "); g != std::string::npos) {
      std::istringstream rates(line.substr(g + 5));
      std::array<double, 3> r{};
      rates >> r[0] >> r[1] >> r[2];
      s.gyro = r;
    }
    samples.push_back(s);
  }
  return samples;
}

class PythonClient : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kPython))
      GTEST_SKIP() << kPython << " is not installed";
  }
  static ProgramRun run_client(const std::string& socket, std::vector<std::string> args) {
    args.insert(args.begin(), {kPython.string(), kClient.string(), "--socket", socket});
    return run_program(args, RunOptions{.stdin_file = {}, .merge_stderr = false, .timeout = 30s});
  }
  TempDir dir_;
};

TEST_F(PythonClient, PrintsStatusAndSamplesNearOneG) {
  DaemonProcess daemon(dir_.path(), fast_sim_config(dir_.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const std::string socket = daemon.socket_path().string();

  const ProgramRun status = run_client(socket, {"--status"});
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("\"class\": \"STATUS\""), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("\"sensor_kind\": \"sim\""), std::string::npos) << status.out;

  const ProgramRun watch = run_client(socket, {"--count", "7"});
  ASSERT_EQ(watch.exit_code, 0) << watch.err;
  const auto samples = printed_samples(watch.out);
  EXPECT_EQ(samples.size(), 7u);
  for (const auto& s : samples) {
    EXPECT_NEAR(s.magnitude, 9.80665, 0.15 * 9.80665);  // uncalibrated: within ~10 % of 1 g
    EXPECT_TRUE(s.uncalibrated);
  }
}

TEST_F(PythonClient, ReadsConsecutiveSamplesFromTheSharedMemoryRing) {
  DaemonProcess daemon(dir_.path(), fast_sim_config(dir_.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const ProgramRun run = run_client(daemon.socket_path().string(), {"--shm", "--count", "20"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto samples = printed_samples(run.out);
  EXPECT_EQ(samples.size(), 20u);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_NEAR(samples[i].magnitude, 9.80665, 0.15 * 9.80665);
    if (i > 0) {
      EXPECT_EQ(samples[i].seq, samples[i - 1].seq + 1)
          << "the Python ring reader skipped or repeated";
    }
  }
}

// With the gyro on, the client asks a 1.6 daemon for ring version 2 and prints the rates; on
// the socket it prints SAMPLE's gyro. Lying still, the raw rate is the sim's zero-rate offset
// (within the datasheet's 20 deg/s), the same on both paths to the printed precision.
TEST_F(PythonClient, PrintsTheGyroFromTheRingAndTheSocket) {
  std::string config = fast_sim_config(dir_.path());
  config.replace(config.find("[sensor]\n"), 9, "[sensor]\ngyro = true\n");
  DaemonProcess daemon(dir_.path(), config);
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const double twenty_dps = 20.0 * 3.14159265358979 / 180.0;
  std::array<double, 3> ring_mean{}, socket_mean{};
  for (const bool shm : {true, false}) {
    std::vector<std::string> args{"--count", "50"};
    if (shm)
      args.insert(args.begin(), "--shm");
    const ProgramRun run = run_client(daemon.socket_path().string(), args);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const auto samples = printed_samples(run.out);
    ASSERT_EQ(samples.size(), 50u);
    auto& mean = shm ? ring_mean : socket_mean;
    for (const auto& s : samples) {
      ASSERT_TRUE(s.gyro) << (shm ? "ring" : "socket") << ": no gyro printed";
      for (int axis = 0; axis < 3; ++axis) {
        EXPECT_LT(std::abs((*s.gyro)[axis]), twenty_dps);
        mean[axis] += (*s.gyro)[axis] / 50.0;
      }
    }
  }
  // Noise 0.05 deg/s per sample at 100 Hz: two means of 50 agree within 0.03 deg/s (5e-4 rad/s).
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(ring_mean[axis], socket_mean[axis], 5e-4) << axis;
  // The offset is not zero (a true error): what the reader printed is the rate, not a blank.
  EXPECT_GT(std::abs(ring_mean[0]) + std::abs(ring_mean[1]) + std::abs(ring_mean[2]), 1e-3);
}

// The chip is gone from 1 simulated second on (0.05 s of wall time at x20) for good: the daemon
// serves, but no sample comes. The client must say so within --timeout, on the socket and on
// the ring alike, with status 1 and no Python traceback.
TEST_F(PythonClient, SaysWhenNoSampleComesInsteadOfWaitingForever) {
  DaemonProcess daemon(dir_.path(), fast_sim_config(dir_.path(), R"([[sim.fault]]
kind = "disconnect"
at_s = 1.0
duration_s = 100000.0
)"));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const std::string socket = daemon.socket_path().string();
  for (const std::vector<std::string>& mode :
       {std::vector<std::string>{"--count", "100000"},
        std::vector<std::string>{"--shm", "--count", "100000"}}) {
    std::vector<std::string> args = mode;
    args.insert(args.end(), {"--timeout", "1"});
    const auto started = std::chrono::steady_clock::now();
    const ProgramRun run = run_client(socket, args);
    const auto took = std::chrono::steady_clock::now() - started;
    EXPECT_EQ(run.exit_code, 1) << mode[0] << ": " << run.err;
    EXPECT_EQ(run.err.find("Traceback"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("for 1 s"), std::string::npos) << mode[0] << ": " << run.err;
    EXPECT_LT(took, 20s) << mode[0] << " waited past its --timeout";
  }
}

TEST_F(PythonClient, SaysWhenNoDaemonListens) {
  const ProgramRun run = run_client((dir_.path() / "nobody.sock").string(), {"--status"});
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.err.find("nobody.sock"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace accelcal::test
