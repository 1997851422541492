// The daemon keeps its sessions' holds (issue 12 item 3): a session at 20 C, then a daemon
// restarted with the sensor at 40 C solves from its own holds plus the kept ones and stores a
// calibration with the temperature model; a corrupt holds.json is moved aside with a log line
// and the daemon runs on.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <filesystem>

#include <algorithm>
#include <fstream>

#include "accelcal/gravity.hpp"
#include "calib/error_metric.hpp"
#include "common/run_program.hpp"
#include "daemon_process.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_store.hpp"
#include "io/hold_store.hpp"
#include "sim/sensor_model.hpp"

namespace accelcal::test {
namespace {

namespace fs = std::filesystem;

const RunOptions kToolOutput{.stdin_file = {}, .merge_stderr = true, .timeout = 10s};

// The simulated chip with datasheet temperature coefficients (the same chip for one seed),
// held at a constant die temperature. In-service refinement is off unless `health` says
// otherwise (it would race the session for the still windows before it).
std::string config_at(const fs::path& dir, double temp_c,
                      const std::string& health = "[health]\nrefine = false\n") {
  std::string config = fast_sim_config(dir, health);
  config.replace(config.find("[sim]\n"), 6,
                 fmt::format("[sim]\nposes = 12\ntemperature_coefficients = \"datasheet\"\n"
                             "temperature_profile = \"constant\"\ntemp_start_c = {}\n",
                             temp_c));
  return config;
}

// One session by commands: until a running solution from >= 8 orientations predicts < 3 mg,
// then ?FINISH.
std::optional<protocol::CalResult> calibrate(DaemonProcess& daemon) {
  if (!daemon.wait_ready())
    return std::nullopt;
  protocol::Connection c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n?CALIBRATE;\n");
  if (!wait_for<protocol::CalProgress>(c, 60s, [](const protocol::CalProgress& p) {
        return p.event == "solution" && p.orientations >= 8 &&
               p.predicted_error_mg.value_or(1e9) < 3.0;
      }))
    return std::nullopt;
  c.send_line("?FINISH;\n");
  return wait_for<protocol::CalResult>(c, 60s);
}

TEST(DaemonKeptHolds, ASecondSessionAtAnotherTemperatureYieldsTheTemperatureModel) {
  TempDir dir;
  fs::create_directories(dir.path() / "state");
  const fs::path holds = dir.path() / "state" / io::HoldStore::kFileName;
  std::ofstream(holds) << "{\"format\": \"accelcal-holds\", \"version\": 1, \"holds\": [";
  std::size_t first_count = 0;
  {
    DaemonProcess daemon(dir.path(), config_at(dir.path(), 20.0));
    const auto result = calibrate(daemon);
    ASSERT_TRUE(result) << daemon.log();
    ASSERT_TRUE(result->accepted) << result->reason << daemon.log();
    // The corrupt file was moved aside, said so, and the session ran without kept holds.
    EXPECT_NE(daemon.log().find("kept holds unusable"), std::string::npos) << daemon.log();
    bool aside = false;
    for (const auto& e : fs::directory_iterator(dir.path() / "state"))
      aside |= e.path().filename().string().starts_with("holds.json.bad-");
    EXPECT_TRUE(aside);
    const io::HoldLoadResult kept = io::HoldStore(dir.path() / "state").load();
    ASSERT_TRUE(kept.error.empty()) << kept.error;
    first_count = kept.holds.size();
    EXPECT_GE(first_count, 8u);
    for (const auto& k : kept.holds) {
      EXPECT_NEAR(k.hold.temp_c, 20.0, 0.5);
      EXPECT_FALSE(k.time_utc.empty());
    }
    const Calibration first = io::load_calibration(dir.path() / "state" / "calibration.json");
    if (first.temperature) {  // one temperature: the drift terms rest on their priors
      EXPECT_NEAR(first.temperature->max_seen_c - first.temperature->min_seen_c, 0.0, 0.5);
    }
  }
  DaemonProcess daemon(dir.path(), config_at(dir.path(), 40.0));
  const auto result = calibrate(daemon);
  ASSERT_TRUE(result) << daemon.log();
  ASSERT_TRUE(result->accepted) << result->reason << daemon.log();
  EXPECT_NE(
      daemon.log().find(fmt::format("solved with {} of {} kept hold(s)", first_count, first_count)),
      std::string::npos)
      << daemon.log();
  const Calibration second = io::load_calibration(dir.path() / "state" / "calibration.json");
  ASSERT_TRUE(second.temperature);
  EXPECT_NEAR(second.temperature->min_seen_c, 20.0, 0.5);
  EXPECT_NEAR(second.temperature->max_seen_c, 40.0, 0.5);
  // The drift terms are now determined by the data, not the prior.
  for (const char* name : {"bt0", "bt1", "bt2"})
    EXPECT_EQ(std::count(second.prior_dominated.begin(), second.prior_dominated.end(), name), 0)
        << name;
  const io::HoldLoadResult kept = io::HoldStore(dir.path() / "state").load();
  ASSERT_TRUE(kept.error.empty()) << kept.error;
  EXPECT_GT(kept.holds.size(), first_count);
  EXPECT_NEAR(kept.holds.front().hold.temp_c, 20.0, 0.5);
  EXPECT_NEAR(kept.holds.back().hold.temp_c, 40.0, 0.5);

  // accelctl show names the model and its span; with a truth (here the stored calibration
  // itself, so the achieved error is 0) and --temp it states the prediction at that temperature.
  const std::string sock = daemon.socket_path().string();
  auto r = run_program({ACCELCTL_PATH, "--socket", sock, "show"}, kToolOutput);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto& drift = second.temperature->bias_per_c;
  EXPECT_NE(r.out.find(fmt::format("offset drift {:+.3f} {:+.3f} {:+.3f} mg/C", drift[0] * 1000.0,
                                   drift[1] * 1000.0, drift[2] * 1000.0)),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(fmt::format("holds seen at {:.1f}..{:.1f} C", second.temperature->min_seen_c,
                                   second.temperature->max_seen_c)),
            std::string::npos)
      << r.out;
  const std::string stored = (dir.path() / "state" / "calibration.json").string();
  r = run_program({ACCELCTL_PATH, "--socket", sock, "show", "--truth", stored, "--temp", "60"},
                  kToolOutput);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(fmt::format("achieved RMS error 0.000 mg over all directions at 60 C "
                                   "(predicted {:.3f} mg there",
                                   second.predicted_rms_error_mg(60.0))),
            std::string::npos)
      << r.out;
  EXPECT_GT(second.predicted_rms_error_mg(60.0), second.predicted_rms_error_mg(30.0));
  r = run_program({ACCELCTL_PATH, "--socket", sock, "show", "--temp", "60"}, kToolOutput);
  EXPECT_EQ(r.exit_code, 2) << r.out;  // --temp needs --truth
}

// Issue 12 item 4: the board warms to 45 C after a calibration at 20 C and the sensor lies still.
// The health check's first still window there is a temperature the kept holds lack: the daemon
// keeps it, re-solves in the background and replaces the stored calibration (the old one goes
// to the history), because the new one predicts far less at 45 C; it says so on the socket.
TEST(DaemonKeptHolds, AStillSensorAtANewTemperatureRefinesTheCalibrationInService) {
  TempDir dir;
  const fs::path state = dir.path() / "state";
  Calibration first;
  std::size_t first_count = 0;
  {
    DaemonProcess daemon(dir.path(), config_at(dir.path(), 20.0));
    const auto result = calibrate(daemon);
    ASSERT_TRUE(result) << daemon.log();
    ASSERT_TRUE(result->accepted) << result->reason << daemon.log();
    first = io::load_calibration(state / "calibration.json");
    first_count = io::HoldStore(state).load().holds.size();
  }
  // 2 s health windows (0.1 s of wall time at time_scale 20), refinement on (the default).
  DaemonProcess daemon(dir.path(), config_at(dir.path(), 45.0, "[health]\nwindow_s = 2\n"));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  protocol::Connection c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  const auto refined = wait_for<protocol::Status>(c, 60s, [](const protocol::Status& s) {
    return s.message && s.message->find("refined in service") != std::string::npos;
  });
  ASSERT_TRUE(refined) << daemon.log();
  EXPECT_NE(refined->message->find("45."), std::string::npos) << *refined->message;
  const Calibration second = io::load_calibration(state / "calibration.json");
  EXPECT_LT(second.predicted_rms_error_mg(45.0), 0.9 * first.predicted_rms_error_mg(45.0));
  // The replaced one is history entry 1, the window is a kept hold at 45 C.
  const auto history = io::CalibrationStore(state).history();
  ASSERT_EQ(history.size(), 1u);
  EXPECT_EQ(history[0].summary.created_utc, first.created_utc);
  const io::HoldLoadResult kept = io::HoldStore(state).load();
  ASSERT_GE(kept.holds.size(), first_count + 1);
  EXPECT_NEAR(kept.holds.back().hold.temp_c, 45.0, 0.5);
  // Against the simulator's truth (fast_sim_config's seed, datasheet coefficients): over all
  // directions at 45 C it is no worse, and it keeps its accuracy at 20 C.
  sim::Mpu6050Tolerance tolerance;
  tolerance.temperature = true;
  const Calibration truth =
      sim::random_mpu6050_error(7, InputUnits::kG, 2, kStandardGravity, tolerance);
  const double before = calib::achieved_rms_error_mg(first, truth, 45.0);
  const double after = calib::achieved_rms_error_mg(second, truth, 45.0);
  std::printf(
      "refined in service: predicted at 45 C %.2f -> %.2f mg, achieved %.2f -> %.2f mg; "
      "at 20 C achieved %.3f -> %.3f mg\n",
      first.predicted_rms_error_mg(45.0), second.predicted_rms_error_mg(45.0), before, after,
      calib::achieved_rms_error_mg(first, truth, 20.0),
      calib::achieved_rms_error_mg(second, truth, 20.0));
  EXPECT_LT(after, before * 1.05);
  EXPECT_LT(calib::achieved_rms_error_mg(second, truth, 20.0),
            2.0 * calib::achieved_rms_error_mg(first, truth, 20.0) + 0.1);
}

}  // namespace
}  // namespace accelcal::test
