// tools/python/accelcal_client.py (the stdlib-only example) against the real daemon: it must
// keep working as the protocol grows.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>

#include "common/run_program.hpp"
#include "daemon_process.hpp"

namespace accelcal::test {
namespace {

const std::filesystem::path kPython = "/usr/bin/python3";
const std::filesystem::path kClient =
    std::filesystem::path(ACCELCAL_SOURCE_DIR) / "tools/python/accelcal_client.py";

TEST(PythonClient, PrintsStatusAndSamplesNearOneG) {
  if (!std::filesystem::exists(kPython))
    GTEST_SKIP() << kPython << " is not installed";
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const std::string socket = daemon.socket_path().string();

  const ProgramRun status =
      run_program({kPython.string(), kClient.string(), "--socket", socket, "--status"});
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("\"class\": \"STATUS\""), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("\"sensor_kind\": \"sim\""), std::string::npos) << status.out;

  const ProgramRun watch =
      run_program({kPython.string(), kClient.string(), "--socket", socket, "--count", "7"});
  ASSERT_EQ(watch.exit_code, 0) << watch.err;
  std::istringstream lines(watch.out);
  std::string line;
  int samples = 0;
  while (std::getline(lines, line)) {
    const auto bar = line.find("|a| ");
    ASSERT_NE(bar, std::string::npos) << line;
    const double g = std::stod(line.substr(bar + 4));
    EXPECT_NEAR(g, 9.80665, 0.15 * 9.80665) << line;  // uncalibrated: within ~10 % of 1 g
    EXPECT_NE(line.find("(uncalibrated)"), std::string::npos) << line;
    ++samples;
  }
  EXPECT_EQ(samples, 7);
}

TEST(PythonClient, ReadsConsecutiveSamplesFromTheSharedMemoryRing) {
  if (!std::filesystem::exists(kPython))
    GTEST_SKIP() << kPython << " is not installed";
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const ProgramRun run =
      run_program({kPython.string(), kClient.string(), "--socket", daemon.socket_path().string(),
                   "--shm", "--count", "20"},
                  RunOptions{.stdin_file = {}, .merge_stderr = false, .timeout = 30s});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::istringstream lines(run.out);
  std::string line;
  std::optional<unsigned long long> last;
  int samples = 0;
  while (std::getline(lines, line)) {
    const unsigned long long seq = std::stoull(line);
    if (last) {
      EXPECT_EQ(seq, *last + 1) << "the Python ring reader skipped or repeated: " << line;
    }
    last = seq;
    const double g = std::stod(line.substr(line.find("|a| ") + 4));
    EXPECT_NEAR(g, 9.80665, 0.15 * 9.80665) << line;
    ++samples;
  }
  EXPECT_EQ(samples, 20);
}

TEST(PythonClient, SaysWhenNoDaemonListens) {
  if (!std::filesystem::exists(kPython))
    GTEST_SKIP() << kPython << " is not installed";
  TempDir dir;
  const ProgramRun run = run_program({kPython.string(), kClient.string(), "--socket",
                                      (dir.path() / "nobody.sock").string(), "--status"});
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.err.find("nobody.sock"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace accelcal::test
