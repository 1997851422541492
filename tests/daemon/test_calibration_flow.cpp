// Whole calibration sessions against the real daemon on the simulated sensor: by commands,
// persistence across a restart, cancel, a corrupted stored file, SIGHUP.
#include <gtest/gtest.h>
#include <signal.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <vector>

#include "calib/error_metric.hpp"
#include "daemon_process.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/calibration_store.hpp"
#include "sim/sensor_model.hpp"
#include "true_up.hpp"

namespace accelcal::test {
namespace {

// A truth file for the simulated sensor, so the test knows the error the daemon must find.
Calibration write_truth(const std::filesystem::path& dir, std::uint64_t seed) {
  Calibration truth = sim::random_mpu6050_error(seed, InputUnits::kG);
  io::save_calibration(dir / "truth.json", truth);
  return truth;
}

std::string truth_config(const std::filesystem::path& dir, const std::string& extra = "") {
  std::string config = fast_sim_config(dir, extra);
  config.replace(config.find("[sim]\n"), 6,
                 "[sim]\nposes = 12\ntruth = \"" + (dir / "truth.json").string() + "\"\n");
  return config;
}

// A daemon on the simulated sensor with a known true error (seed 11, the guided operator), and
// a client watching it.
struct CalibratingDaemon {
  TempDir dir;
  Calibration truth = write_truth(dir.path(), 11);
  DaemonProcess daemon{dir.path(), truth_config(dir.path())};
  std::optional<protocol::Connection> client;
};

// Connects, watches and starts a calibration session: fails (with the daemon's log) unless the
// session has started.
::testing::AssertionResult start_calibrating(CalibratingDaemon& d) {
  if (!d.daemon.wait_ready())
    return ::testing::AssertionFailure() << "accelcald did not start: " << d.daemon.log();
  d.client.emplace(d.daemon.connect());
  d.client->send_line("?WATCH={\"enable\":true};\n");
  d.client->send_line("?CALIBRATE;\n");
  if (!wait_for<protocol::CalProgress>(*d.client, 5s,
                                       [](const auto& p) { return p.event == "started"; }))
    return ::testing::AssertionFailure() << "no session started: " << d.daemon.log();
  return ::testing::AssertionSuccess();
}

TEST(DaemonCalibration, WholeSessionByCommandsFindsTheTrueError) {
  CalibratingDaemon session;
  ASSERT_TRUE(start_calibrating(session));
  protocol::Connection& c = *session.client;
  // Every new orientation is announced; from the third on a running solution follows with a
  // predicted error and a next orientation (unit vector).
  std::set<std::size_t> announced;
  std::optional<protocol::CalProgress> solution;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  // Until the running result would pass the gate (the guided operator brings up to 12 poses).
  while (std::chrono::steady_clock::now() < deadline &&
         (!solution || !(solution->predicted_error_mg.value_or(1e9) < 5.0))) {
    auto p = wait_for<protocol::CalProgress>(c, 10s);
    ASSERT_TRUE(p) << session.daemon.log();
    if (p->event == "orientation")
      announced.insert(p->orientations);
    if (p->event == "solution") {
      EXPECT_GE(p->orientations, 3u);
      ASSERT_TRUE(p->predicted_error_mg);
      ASSERT_TRUE(p->next_orientation);
      const auto& n = *p->next_orientation;
      EXPECT_NEAR(std::hypot(n[0], n[1], n[2]), 1.0, 1e-9);
      solution = p;
    }
  }
  ASSERT_TRUE(solution) << session.daemon.log();
  EXPECT_TRUE(announced.count(1) && announced.count(2) && announced.count(3));
  c.send_line("?FINISH;\n");
  const auto result = wait_for<protocol::CalResult>(c, 30s);
  ASSERT_TRUE(result) << session.daemon.log();
  ASSERT_TRUE(result->accepted) << result->reason;
  const Calibration solved = io::calibration_from_json(result->calibration, "CAL_RESULT");
  const double predicted = solved.quality.predicted_rms_error_mg;
  const double achieved = calib::achieved_rms_error_mg(solved, session.truth);
  const double uncorrected =
      calib::achieved_rms_error_mg(Calibration::nominal(InputUnits::kG), session.truth);
  EXPECT_LT(achieved, uncorrected / 5.0);
  // The prediction is a 1-sigma RMS figure: the achieved error stays within a few of it.
  EXPECT_LT(achieved, 3.0 * predicted + 0.5) << "predicted " << predicted;
  // Stored atomically where the configuration says, and served from now on.
  const Calibration stored = io::load_calibration(session.daemon.state_dir() / "calibration.json");
  EXPECT_TRUE(stored.matrix.isApprox(solved.matrix, 1e-12));
  const auto sample = wait_for<protocol::Sample>(c, 5s, [](const auto& s) { return s.calibrated; });
  ASSERT_TRUE(sample);
}

Eigen::Vector3d to_vector(const protocol::Vector3& v) {
  return {v[0], v[1], v[2]};
}

// Closed loop: after each hold the guided operator waits (still) for the guidance that includes
// that hold, then turns to it. So every new orientation after the three opening ones is where
// the first running solution after the previous hold pointed (before, the operator turned
// before the guidance came and held directions the solver had chosen one pose earlier).
TEST(DaemonCalibration, GuidedOperatorHoldsTheDirectionTheDaemonAskedFor) {
  CalibratingDaemon session;
  ASSERT_TRUE(start_calibrating(session));
  protocol::Connection& c = *session.client;
  Eigen::Vector3d asked = Eigen::Vector3d::Zero();  // the first guidance since the latest hold
  bool after_revisit = false;  // the operator then picks a direction of its own
  std::vector<double> misses_deg;
  std::size_t orientations = 0;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (orientations < 9 && std::chrono::steady_clock::now() < deadline) {
    auto p = wait_for<protocol::CalProgress>(c, 10s);
    ASSERT_TRUE(p) << session.daemon.log();
    if (p->event == "solution" && asked.isZero() && p->next_orientation)
      asked = to_vector(*p->next_orientation);
    if (p->event != "orientation" && p->event != "revisit")
      continue;
    ASSERT_TRUE(p->gravity);
    if (p->event == "orientation") {
      orientations = p->orientations;
      if (orientations >= 4 && !asked.isZero() && !after_revisit) {
        const double cos_angle = true_up(session.truth, to_vector(*p->gravity)).dot(asked);
        misses_deg.push_back(std::acos(std::clamp(cos_angle, -1.0, 1.0)) * 180.0 / M_PI);
      }
    }
    after_revisit = p->event == "revisit";
    asked.setZero();
  }
  ASSERT_GE(orientations, 9u) << session.daemon.log();
  ASSERT_GE(misses_deg.size(), 4u) << session.daemon.log();
  for (std::size_t i = 0; i < misses_deg.size(); ++i)
    EXPECT_LT(misses_deg[i], 2.0) << "guided pose " << i + 1 << " is not the one asked for";
  c.send_line("?CANCEL;\n");
  EXPECT_TRUE(wait_for<protocol::CalResult>(c, 10s));
}

TEST(DaemonCalibration, StoredCalibrationSurvivesARestartAndCancelKeepsIt) {
  TempDir dir;
  Calibration previous = sim::random_mpu6050_error(5, InputUnits::kG);
  previous.created_utc = "2026-01-01T00:00:00Z";
  previous.quality.predicted_rms_error_mg = 0.8;
  io::CalibrationStore(dir.path() / "state").replace(previous, io::QualityGate::kPassed);
  const std::string config = fast_sim_config(dir.path());
  for (int run = 0; run < 2; ++run) {
    DaemonProcess daemon(dir.path(), config);
    ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
    auto c = daemon.connect();
    const auto status = ask_status(c);
    ASSERT_TRUE(status);
    EXPECT_TRUE(status->calibrated);
    EXPECT_EQ(status->calibration_created_utc.value_or(""), previous.created_utc);
    c.send_line("?WATCH={\"enable\":true,\"raw\":true};\n");
    const auto s = wait_for<protocol::Sample>(c, 5s);
    ASSERT_TRUE(s);
    EXPECT_TRUE(s->calibrated);
    const Eigen::Vector3d p((*s->raw_g)[0], (*s->raw_g)[1], (*s->raw_g)[2]);
    const Eigen::Vector3d expected = previous.apply(p);
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_NEAR(s->acc_mps2[static_cast<std::size_t>(axis)], expected[axis], 1e-5);
    if (run == 0) {
      // A session that is cancelled leaves the stored calibration as it was.
      c.send_line("?CALIBRATE;\n");
      ASSERT_TRUE(wait_for<protocol::CalProgress>(
          c, 5s, [](const auto& progress) { return progress.event == "started"; }));
      c.send_line("?CANCEL;\n");
      const auto result = wait_for<protocol::CalResult>(c, 5s);
      ASSERT_TRUE(result);
      EXPECT_FALSE(result->accepted);
      EXPECT_NE(result->reason.find("cancelled"), std::string::npos);
    }
    c.send_line("?CALIBRATION;\n");
    const auto info = wait_for<protocol::CalibrationInfo>(c, 5s);
    ASSERT_TRUE(info);
    const Calibration served = io::calibration_from_json(info->calibration, "CALIBRATION");
    EXPECT_TRUE(served.matrix.isApprox(previous.matrix, 1e-12));
    EXPECT_EQ(served.created_utc, previous.created_utc);
  }
}

TEST(DaemonCalibration, HistoryListsTheReplacedCalibrationAndRestoreBringsItBack) {
  TempDir dir;
  Calibration older = sim::random_mpu6050_error(6, InputUnits::kG);
  older.created_utc = "2026-01-01T00:00:00Z";
  older.quality.predicted_rms_error_mg = 0.9;
  older.quality.orientations = 7;
  Calibration newer = sim::random_mpu6050_error(7, InputUnits::kG);
  newer.created_utc = "2026-02-01T00:00:00Z";
  newer.quality.predicted_rms_error_mg = 0.6;
  {
    io::CalibrationStore store(dir.path() / "state");
    store.replace(older, io::QualityGate::kPassed);
    store.replace(newer, io::QualityGate::kPassed);
  }
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?HISTORY;\n");
  auto history = wait_for<protocol::History>(c, 5s);
  ASSERT_TRUE(history);
  ASSERT_EQ(history->entries.size(), 1u);
  EXPECT_EQ(history->entries[0].number, 1u);
  EXPECT_EQ(history->entries[0].created_utc.value_or(""), older.created_utc);
  EXPECT_DOUBLE_EQ(history->entries[0].predicted_error_mg.value_or(0.0), 0.9);
  EXPECT_EQ(history->entries[0].orientations, 7u);

  // Entry 2 does not exist: refused, nothing changes.
  c.send_line("?RESTORE={\"number\":2};\n");
  auto refused = wait_for<protocol::ErrorMessage>(c, 5s);
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->message.find("no history entry 2"), std::string::npos) << refused->message;

  // Restoring entry 1 puts the older one in use, and the newer one becomes entry 1.
  c.send_line("?RESTORE={\"number\":1};\n");
  const auto status = wait_for<protocol::Status>(c, 5s);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->calibration_created_utc.value_or(""), older.created_utc);
  EXPECT_DOUBLE_EQ(status->predicted_error_mg.value_or(0.0), 0.9);
  c.send_line("?WATCH={\"enable\":true,\"raw\":true};\n");
  const auto s = wait_for<protocol::Sample>(c, 5s);
  ASSERT_TRUE(s);
  const Eigen::Vector3d p((*s->raw_g)[0], (*s->raw_g)[1], (*s->raw_g)[2]);
  const Eigen::Vector3d expected = older.apply(p);
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(s->acc_mps2[static_cast<std::size_t>(axis)], expected[axis], 1e-5);
  c.send_line("?HISTORY;\n");
  history = wait_for<protocol::History>(c, 5s);
  ASSERT_TRUE(history);
  // The one it replaced is entry 1; the restored one's file stays in the history as entry 2.
  ASSERT_EQ(history->entries.size(), 2u);
  EXPECT_EQ(history->entries[0].created_utc.value_or(""), newer.created_utc);
  EXPECT_EQ(history->entries[1].created_utc.value_or(""), older.created_utc);
  // What is on disk agrees (a restart keeps the restored one).
  EXPECT_EQ(io::load_calibration(dir.path() / "state" / "calibration.json").created_utc,
            older.created_utc);

  // While a session runs its result would replace the restored one: refused with the reason.
  c.send_line("?CALIBRATE;\n");
  ASSERT_TRUE(wait_for<protocol::CalProgress>(
      c, 5s, [](const auto& progress) { return progress.event == "started"; }));
  c.send_line("?RESTORE={\"number\":1};\n");
  refused = wait_for<protocol::ErrorMessage>(c, 5s);
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->message.find("calibrating"), std::string::npos) << refused->message;
  c.send_line("?CANCEL;\n");
  EXPECT_TRUE(wait_for<protocol::CalResult>(c, 5s));
}

TEST(DaemonCalibration, CorruptedStoredFileIsMovedAsideAndTheDaemonRunsUncalibrated) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "state");
  std::ofstream(dir.path() / "state" / "calibration.json")
      << "{\"format\": \"accelcal-calibration\", ";
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  const auto status = ask_status(c);
  ASSERT_TRUE(status);
  EXPECT_FALSE(status->calibrated);
  ASSERT_TRUE(status->calibration_note);
  EXPECT_NE(status->calibration_note->find("moved aside"), std::string::npos)
      << *status->calibration_note;
  EXPECT_NE(daemon.log().find("running uncalibrated"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "state" / "calibration.json"));
  int bad_files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path() / "state"))
    bad_files += entry.path().filename().string().find("calibration.json.bad") == 0 ? 1 : 0;
  EXPECT_EQ(bad_files, 1);
  c.send_line("?WATCH={\"enable\":true};\n");
  const auto s = wait_for<protocol::Sample>(c, 5s);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->calibrated);
}

TEST(DaemonCalibration, AStoredCalibrationFromAnotherRangeIsRefusedAndKept) {
  TempDir dir;
  Calibration other = sim::random_mpu6050_error(6, InputUnits::kG);
  other.sensor.range_g = 8;  // the daemon below runs the default +-2 g
  io::CalibrationStore(dir.path() / "state").replace(other, io::QualityGate::kPassed);
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  const auto status = ask_status(c);
  ASSERT_TRUE(status);
  EXPECT_FALSE(status->calibrated);
  ASSERT_TRUE(status->calibration_note) << daemon.log();
  EXPECT_NE(status->calibration_note->find("made at +-8 g"), std::string::npos)
      << *status->calibration_note;
  EXPECT_NE(status->calibration_note->find("runs at +-2 g"), std::string::npos)
      << *status->calibration_note;
  // Not moved aside: the file is good for the range it was made at.
  const Calibration kept = io::load_calibration(dir.path() / "state" / "calibration.json");
  EXPECT_EQ(kept.sensor.range_g, 8);
  EXPECT_TRUE(kept.matrix.isApprox(other.matrix, 1e-9));
}

TEST(DaemonCalibration, SighupReloadsTheConfigurationAndSurvivesABadOne) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Watch>(c, 5s));
  std::string config = fast_sim_config(dir.path());
  config.replace(config.find("[socket]\n"), 9, "[socket]\nmax_line = 100\n");
  std::ofstream(daemon.config_path()) << config;
  daemon.signal(SIGHUP);
  ASSERT_TRUE(wait_for<protocol::Status>(c, 10s, [](const auto& s) {
    return s.message && s.message->find("configuration reloaded") != std::string::npos;
  })) << daemon.log();
  c.send_line("?STATUS;" + std::string(200, ' ') + "\n");
  const auto error = wait_for<protocol::ErrorMessage>(c, 5s);
  ASSERT_TRUE(error);
  EXPECT_NE(error->message.find("longer than 100"), std::string::npos) << error->message;

  std::ofstream(daemon.config_path()) << "[socket]\nmax_line = \"long\"\n";
  daemon.signal(SIGHUP);
  const auto failed = wait_for<protocol::Status>(c, 10s, [](const auto& s) {
    return s.message && s.message->find("reload failed") != std::string::npos;
  });
  ASSERT_TRUE(failed) << daemon.log();
  EXPECT_NE(failed->message->find("accelcald.toml:2:"), std::string::npos) << *failed->message;
  EXPECT_TRUE(wait_for<protocol::Sample>(c, 5s));  // still streaming
}

}  // namespace
}  // namespace accelcal::test
