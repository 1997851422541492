// The carrier's frame against the real daemon on the simulated chip mounted rotated in its
// carrier ([sim] mount_*_deg): `accelctl level` finds the mounting, the published roll and
// pitch of the level carrier are then zero within 0.02 deg, the alignment is stored with the
// calibration (history kept) and `--clear` undoes it; a moving carrier is refused with the
// reason; a hand-edited rotation that is no rotation is refused naming the field.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "accelcal/alignment.hpp"
#include "common/run_program.hpp"
#include "daemon_process.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "protocol/codec.hpp"
#include "sim/sensor_model.hpp"

namespace accelcal::test {
namespace {

const RunOptions kCombinedOutput{.stdin_file = {}, .merge_stderr = true, .timeout = 30s};

// The chip turned 3.0 deg in its carrier (roll 2.4, pitch 1.8: sqrt(2.4^2 + 1.8^2) = 3.0).
constexpr double kMountRollDeg = 2.4;
constexpr double kMountPitchDeg = 1.8;
constexpr double kTargetDeg = 0.02;

// The simulated chip's true error is also the stored calibration, so what is measured is the
// level alignment alone. level_still_s = 20: the level pose's mean of 2000 samples has a
// tilt noise of 0.2 deg / sqrt(2000) = 0.0045 deg per axis at the simulator's 3.5 mg.
std::string level_config(const std::filesystem::path& dir, const std::string& sim_extra = "") {
  Calibration truth = sim::random_mpu6050_error(23, InputUnits::kG);
  io::save_calibration(dir / "truth.json", truth);
  std::filesystem::create_directories(dir / "state");
  io::save_calibration(dir / "state" / "calibration.json", truth);
  // Into fast_sim_config's own tables (toml refuses a table defined twice).
  std::string config = fast_sim_config(dir);
  config.replace(
      config.find("[sim]\n"), 6,
      fmt::format("[sim]\ntruth = \"{}\"\nmount_roll_deg = {}\nmount_pitch_deg = {}\n{}",
                  (dir / "truth.json").string(), kMountRollDeg, kMountPitchDeg, sim_extra));
  config.replace(config.find("[calibration]\n"), 14,
                 "[calibration]\nlevel_still_s = 20\nlevel_timeout_s = 60\n");
  return config;
}

// A sample that carries the tilt, `after` samples of stillness into a hold.
std::optional<protocol::Sample> tilt_sample(protocol::Connection& c, int after) {
  int seen = 0;
  return wait_for<protocol::Sample>(c, 20s, [&](const protocol::Sample& s) {
    if (!s.roll_deg)
      seen = 0;
    return s.roll_deg && ++seen >= after;
  });
}

TEST(DaemonLevel, LevelFindsTheMountingAndTheLevelCarrierReadsZero) {
  TempDir dir;
  DaemonProcess daemon{dir.path(), level_config(dir.path())};
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const std::string sock = daemon.socket_path().string();
  auto watcher = daemon.connect();
  watcher.send_line("?WATCH={\"tilt\":true};\n");
  const auto echo = wait_for<protocol::Watch>(watcher, 5s);
  ASSERT_TRUE(echo && echo->tilt);

  // Before: the chip's own frame shows the mounting.
  const auto before = tilt_sample(watcher, 300);
  ASSERT_TRUE(before) << daemon.log();
  EXPECT_NEAR(*before->roll_deg, kMountRollDeg, 0.05);
  EXPECT_NEAR(*before->pitch_deg, kMountPitchDeg, 0.05);

  auto r = run_program({ACCELCTL_PATH, "--socket", sock, "level"}, kCombinedOutput);
  ASSERT_EQ(r.exit_code, 0) << r.out << daemon.log();
  EXPECT_NE(r.out.find("level stored: roll +2."), std::string::npos) << r.out;

  // After: the published roll and pitch of the carrier, resting level, are zero.
  const auto after = tilt_sample(watcher, 4000);
  ASSERT_TRUE(after) << daemon.log();
  std::printf(
      "level carrier after accelctl level: roll %+.4f deg, pitch %+.4f deg (mount %.1f, "
      "%.1f; before %+.4f %+.4f)\n",
      *after->roll_deg, *after->pitch_deg, kMountRollDeg, kMountPitchDeg, *before->roll_deg,
      *before->pitch_deg);
  EXPECT_LT(std::abs(*after->roll_deg), kTargetDeg);
  EXPECT_LT(std::abs(*after->pitch_deg), kTargetDeg);
  const double g =
      std::sqrt(after->acc_mps2[0] * after->acc_mps2[0] + after->acc_mps2[1] * after->acc_mps2[1] +
                after->acc_mps2[2] * after->acc_mps2[2]);
  EXPECT_GT(after->acc_mps2[2] / g, std::cos(1.0 * 3.14159 / 180.0));  // +z is up now

  // Stored with the calibration (version 3), the previous file in the history.
  const Calibration stored = io::load_calibration(daemon.state_dir() / "calibration.json");
  ASSERT_TRUE(stored.alignment);
  const MountAngles m = mount_angles(stored.alignment->rotation);
  EXPECT_NEAR(m.roll_deg, kMountRollDeg, kTargetDeg);
  EXPECT_NEAR(m.pitch_deg, kMountPitchDeg, kTargetDeg);
  EXPECT_FALSE(std::filesystem::is_empty(daemon.state_dir() / "history"));

  r = run_program({ACCELCTL_PATH, "--socket", sock, "show"}, kCombinedOutput);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("alignment:  carrier's frame"), std::string::npos) << r.out;

  r = run_program({ACCELCTL_PATH, "--socket", sock, "level", "--clear"}, kCombinedOutput);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("level cleared"), std::string::npos) << r.out;
  EXPECT_FALSE(io::load_calibration(daemon.state_dir() / "calibration.json").alignment);
  // The watcher's socket still holds the samples sent while accelctl ran, levelled ones: more
  // than 300 when accelctl is slow (under ASan). The chip's frame must show the mounting again.
  // Both angles: the tilt is the mean over the hold so far, which restarts when the published
  // frame changes, so the first samples after it average few readings (one angle may be near
  // by chance while the other is not yet: seen under ASan, pitch 1.739 for 1.8).
  const auto cleared = wait_for<protocol::Sample>(watcher, 20s, [](const protocol::Sample& s) {
    return s.roll_deg && s.pitch_deg && std::abs(*s.roll_deg - kMountRollDeg) < 0.05 &&
           std::abs(*s.pitch_deg - kMountPitchDeg) < 0.05;
  });
  ASSERT_TRUE(cleared) << "roll and pitch did not return to the mounting after level --clear";
  r = run_program({ACCELCTL_PATH, "--socket", sock, "level", "--clear"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("nothing to clear"), std::string::npos) << r.out;
}

TEST(DaemonLevel, AMovingCarrierIsRefusedWithTheReason) {
  TempDir dir;
  DaemonProcess daemon{dir.path(), level_config(dir.path(), "idle = \"moving\"\n")};
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const auto r = run_program({ACCELCTL_PATH, "--socket", daemon.socket_path().string(), "level"},
                             kCombinedOutput);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("level refused: the carrier is moving"), std::string::npos) << r.out;
  EXPECT_FALSE(io::load_calibration(daemon.state_dir() / "calibration.json").alignment);
}

TEST(DaemonLevel, AHandEditedRotationThatIsNoRotationIsRefusedNamingTheField) {
  TempDir dir;
  const std::string config = level_config(dir.path());
  Calibration cal = io::load_calibration(dir.path() / "state" / "calibration.json");
  cal.alignment = CarrierAlignment{};
  auto j = io::calibration_to_json(cal);
  j["alignment"]["rotation"][0][0] = 1.01;  // a scale, not a rotation
  std::ofstream(dir.path() / "state" / "calibration.json") << io::json_to_text(j);
  DaemonProcess daemon{dir.path(), config};
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  const auto status = ask_status(c);
  ASSERT_TRUE(status);
  EXPECT_FALSE(status->calibrated);
  ASSERT_TRUE(status->calibration_note);
  EXPECT_NE(status->calibration_note->find("field 'alignment'.'rotation': not a rotation"),
            std::string::npos)
      << *status->calibration_note;
}

}  // namespace
}  // namespace accelcal::test
