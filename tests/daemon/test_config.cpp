// load_config on real files: every key read into its field, every range refused at its
// position (in the key's own type), and the checks --check-config shares with a start (the
// driver's rate limits, the socket group, the simulated sensor's truth file, [gpio] positions,
// special files given as --config, errors in -o overrides reported against the override).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "accelcal/error.hpp"
#include "common/files.hpp"
#include "common/temp_dir.hpp"
#include "daemon/config.hpp"
#include "daemon/gpio_link.hpp"
#include "daemon/sim_sensor.hpp"
#include "sensor/mpu6050.hpp"
#include "sim/gyro_model.hpp"

namespace accelcal::daemon {
namespace {

using test::spit;
using test::TempDir;

// The message of the accelcal::Error load_config throws, or "no error".
std::string error_of(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    (void)load_config(path, overrides);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

// A valid calibration file in `units`.
std::string calibration_text(const std::string& units) {
  return R"({"format":"accelcal-calibration","version":1,"model":"full","input_units":")" + units +
         R"(","gravity_mps2":9.80665,"matrix":[[1,0,0],[0,1,0],[0,0,1]],"bias":[0.01,0,0]})";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(LoadConfig, EveryKeyIsReadIntoItsField) {
  TempDir dir;
  spit(dir / "truth.json", calibration_text("g"));
  const auto path = dir / "all.toml";
  spit(path,
       "[sensor]\nkind = \"sim\"\nbus = \"/dev/i2c-7\"\naddress = 0x69\nrange_g = 8\n"
       "dlpf_hz = 44\nrate_hz = 250\nfifo = false\npoll_hz = 50\n"
       "[sim]\ntruth = \"" +
           (dir / "truth.json").string() +
           "\"\nseed = 77\n"
           "noise_g = 0.01\ngyro_noise_dps = 0.02\noperator = \"random\"\nposes = 12\nhold_s = "
           "2.5\nturn_s = 0.5\n"
           "hand_held = true\ntime_scale = 20\ntemperature_coefficients = \"datasheet\"\n"
           "temperature_profile = \"ramp\"\ntemp_start_c = 10\ntemp_end_c = 40\n"
           "temp_tau_s = 100\ntemp_ramp_s = 200\nmax_tilt_deg = 12\n"
           "[[sim.fault]]\nkind = \"disconnect\"\nat_s = 5\nduration_s = 2\n"
           "[calibration]\nmodel = \"paper\"\nmin_orientations = 4\ndistinct_angle_deg = 12\n"
           "still_s = 2\ntarget_error_mg = 0.5\nmax_orientations = 30\ntimeout_s = 90\n"
           "start_when_uncalibrated = false\nlatitude_deg = 45\nheight_m = 100\n"
           "state_directory = \"/tmp/state\"\nhistory = 9\nmax_residual_rms_mg = 15\n"
           "max_predicted_error_mg = 5\nreachable_tilt_deg = 15\nreachable_hold_s = 20\n"
           "[health]\nenabled = false\nwindow_s = 20\ndegraded_sigmas = 4\n"
           "recalibrate_sigmas = 8\nrecalibrate_windows = 5\nmax_predicted_error_mg = 7\n"
           "[socket]\npath = \"/tmp/a.sock\"\nmode = \"0600\"\ngroup = \"root\"\n"
           "max_clients = 7\nmax_line = 1000\nqueue_messages = 64\ndrop_limit = 99\n"
           "io_uring = false\n"
           "[logging]\nlevel = \"debug\"\n");
  const Config c = load_config(path.string());
  EXPECT_EQ(c.source, path.string());
  EXPECT_EQ(c.sensor.kind, "sim");
  EXPECT_EQ(c.sensor.bus, "/dev/i2c-7");
  EXPECT_EQ(c.sensor.address, 0x69);
  EXPECT_EQ(c.sensor.range_g, 8);
  EXPECT_EQ(c.sensor.dlpf_hz, 44);
  EXPECT_EQ(c.sensor.rate_hz, 250.0);
  EXPECT_FALSE(c.sensor.fifo);
  EXPECT_EQ(c.sensor.poll_hz, 50.0);
  EXPECT_EQ(c.sim.truth, (dir / "truth.json").string());
  EXPECT_EQ(c.sim.gyro_noise_dps, 0.02);
  EXPECT_EQ(c.sim.seed, 77u);
  EXPECT_EQ(c.sim.noise_g, 0.01);
  EXPECT_EQ(c.sim.operator_mode, "random");
  EXPECT_EQ(c.sim.poses, 12);
  EXPECT_EQ(c.sim.hold_s, 2.5);
  EXPECT_EQ(c.sim.turn_s, 0.5);
  EXPECT_TRUE(c.sim.hand_held);
  EXPECT_EQ(c.sim.time_scale, 20.0);
  EXPECT_EQ(c.sim.temperature_coefficients, "datasheet");
  EXPECT_EQ(c.sim.temperature_profile, "ramp");
  EXPECT_EQ(c.sim.temp_start_c, 10.0);
  EXPECT_EQ(c.sim.temp_end_c, 40.0);
  EXPECT_EQ(c.sim.temp_tau_s, 100.0);
  EXPECT_EQ(c.sim.temp_ramp_s, 200.0);
  EXPECT_EQ(c.sim.max_tilt_deg, 12.0);
  ASSERT_EQ(c.sim.faults.size(), 1u);
  EXPECT_EQ(c.sim.faults[0].at_s, 5.0);
  EXPECT_EQ(c.sim.faults[0].duration_s, 2.0);
  EXPECT_EQ(c.calibration.model, "paper");
  EXPECT_EQ(c.calibration.min_orientations, 4);
  EXPECT_EQ(c.calibration.distinct_angle_deg, 12.0);
  EXPECT_EQ(c.calibration.still_s, 2.0);
  EXPECT_EQ(c.calibration.target_error_mg, 0.5);
  EXPECT_EQ(c.calibration.max_orientations, 30);
  EXPECT_EQ(c.calibration.timeout_s, 90.0);
  EXPECT_FALSE(c.calibration.start_when_uncalibrated);
  EXPECT_EQ(c.calibration.latitude_deg, 45.0);
  EXPECT_EQ(c.calibration.height_m, 100.0);
  EXPECT_EQ(c.calibration.state_directory, "/tmp/state");
  EXPECT_EQ(c.calibration.history, 9);
  EXPECT_EQ(c.calibration.max_residual_rms_mg, 15.0);
  EXPECT_EQ(c.calibration.max_predicted_error_mg, 5.0);
  EXPECT_EQ(c.calibration.reachable_tilt_deg, 15.0);
  EXPECT_EQ(c.calibration.reachable_hold_s, 20.0);
  EXPECT_EQ(asked_hold_s(c.calibration), 20.0);
  EXPECT_NEAR(c.gravity(), 9.806, 0.002);  // WGS-84 at 45 degrees, 100 m
  EXPECT_FALSE(c.health.enabled);
  EXPECT_EQ(c.health.check.window_s, 20.0);
  EXPECT_EQ(c.health.check.degraded_sigmas, 4.0);
  EXPECT_EQ(c.health.check.recalibrate_sigmas, 8.0);
  EXPECT_EQ(c.health.check.recalibrate_windows, 5);
  EXPECT_EQ(c.health.check.max_predicted_error_mg, 7.0);
  EXPECT_EQ(c.socket.path, "/tmp/a.sock");
  EXPECT_EQ(c.socket.mode, 0600u);
  EXPECT_EQ(c.socket.group, "root");
  EXPECT_EQ(c.socket.max_clients, 7);
  EXPECT_EQ(c.socket.max_line, 1000u);
  EXPECT_EQ(c.socket.queue_messages, 64u);
  EXPECT_EQ(c.socket.drop_limit, 99u);
  EXPECT_FALSE(c.socket.io_uring);
  EXPECT_EQ(c.logging.level, "debug");
}

TEST(LoadConfig, NoFileMeansTheDocumentedDefaults) {
  const Config c = load_config("");
  const Config d;
  EXPECT_EQ(c.sensor.kind, d.sensor.kind);
  EXPECT_EQ(c.sensor.rate_hz, 100.0);
  EXPECT_EQ(c.calibration.history, 5);
  EXPECT_EQ(c.socket.max_clients, 128);
  EXPECT_EQ(c.gravity(), 9.80665);
}

// One numeric key: the ends of its range load, a step beyond each end is refused naming the
// key, the range and the value's position.
struct RangeCase {
  std::string section, key;
  std::string lowest, highest, below, above;
  std::function<double(const Config&)> field;
  std::string extra = {};  // other lines the section needs ([sensor] kind = "sim" for time_scale)
};

std::vector<RangeCase> range_cases() {
  return {
      {"sensor", "address", "0x08", "0x77", "0x07", "0x78",
       [](auto& c) { return c.sensor.address; }},
      {"sensor", "rate_hz", std::to_string(sensor::Mpu6050Config::kMinRateHz),
       std::to_string(sensor::Mpu6050Config::kMaxRateHz),
       std::to_string(sensor::Mpu6050Config::kMinRateHz - 1),
       std::to_string(sensor::Mpu6050Config::kMaxRateHz + 1),
       [](auto& c) { return c.sensor.rate_hz; }},
      {"sensor", "poll_hz", "0", "10000", "-1", "10001", [](auto& c) { return c.sensor.poll_hz; }},
      {"sim", "noise_g", "0", "1", "-0.1", "1.5", [](auto& c) { return c.sim.noise_g; }},
      {"sim", "poses", "1", "1000", "0", "1001", [](auto& c) { return c.sim.poses; }},
      {"sim", "hold_s", "0.1", "3600", "0.05", "3601", [](auto& c) { return c.sim.hold_s; }},
      {"sim", "turn_s", "0.05", "60", "0.01", "61", [](auto& c) { return c.sim.turn_s; }},
      {"sim", "time_scale", "0.01", "1000", "0.001", "1001",
       [](auto& c) { return c.sim.time_scale; }, "[sensor]\nkind = \"sim\"\n"},
      {"sim", "temp_start_c", "-40", "85", "-41", "86", [](auto& c) { return c.sim.temp_start_c; }},
      {"sim", "temp_end_c", "-40", "85", "-41", "86", [](auto& c) { return c.sim.temp_end_c; }},
      {"sim", "temp_tau_s", "1", "1e6", "0.5", "1.1e6", [](auto& c) { return c.sim.temp_tau_s; }},
      {"sim", "temp_ramp_s", "1", "1e6", "0.5", "1.1e6", [](auto& c) { return c.sim.temp_ramp_s; }},
      {"sim", "max_tilt_deg", "0", "180", "-1", "181", [](auto& c) { return c.sim.max_tilt_deg; }},
      {"calibration", "min_orientations", "3", "100", "2", "101",
       [](auto& c) { return c.calibration.min_orientations; }},
      {"calibration", "distinct_angle_deg", "1", "90", "0.5", "91",
       [](auto& c) { return c.calibration.distinct_angle_deg; }},
      {"calibration", "still_s", "0.1", "60", "0.05", "61",
       [](auto& c) { return c.calibration.still_s; }},
      {"calibration", "target_error_mg", "0", "1000", "-1", "1001",
       [](auto& c) { return c.calibration.target_error_mg; }},
      {"calibration", "max_orientations", "3", "1000", "2", "1001",
       [](auto& c) { return c.calibration.max_orientations; }},
      {"calibration", "timeout_s", "1", "1e6", "0.5", "1.1e6",
       [](auto& c) { return c.calibration.timeout_s; }},
      {"calibration", "gravity_mps2", "9.7", "9.9", "9.69", "9.91",
       [](auto& c) { return *c.calibration.gravity_mps2; }},
      {"calibration", "latitude_deg", "-90", "90", "-90.5", "90.5",
       [](auto& c) { return *c.calibration.latitude_deg; }},
      {"calibration", "height_m", "-12000", "100000", "-12001", "100001",
       [](auto& c) { return c.calibration.height_m; }},
      {"calibration", "history", "0", "1000", "-1", "1001",
       [](auto& c) { return c.calibration.history; }},
      {"calibration", "max_residual_rms_mg", "0", "1000", "-1", "1001",
       [](auto& c) { return c.calibration.max_residual_rms_mg; }},
      {"calibration", "max_predicted_error_mg", "0", "1000", "-1", "1001",
       [](auto& c) { return c.calibration.max_predicted_error_mg; }},
      {"health", "window_s", "1", "3600", "0.5", "3601",
       [](auto& c) { return c.health.check.window_s; }},
      // The two sigmas also keep recalibrate >= degraded (defaults 3 and 6): each is taken to
      // the other's default at that end.
      {"health", "degraded_sigmas", "1", "6", "0.5", "101",
       [](auto& c) { return c.health.check.degraded_sigmas; }},
      {"health", "recalibrate_sigmas", "3", "100", "0.5", "101",
       [](auto& c) { return c.health.check.recalibrate_sigmas; }},
      {"health", "recalibrate_windows", "1", "1000", "0", "1001",
       [](auto& c) { return c.health.check.recalibrate_windows; }},
      {"health", "max_predicted_error_mg", "0.01", "1000", "0.001", "1001",
       [](auto& c) { return c.health.check.max_predicted_error_mg; }},
      {"socket", "max_clients", "1", "4096", "0", "4097",
       [](auto& c) { return c.socket.max_clients; }},
      {"socket", "max_line", "64", "1048576", "63", "1048577",
       [](auto& c) { return static_cast<double>(c.socket.max_line); }},
      {"socket", "queue_messages", "8", "1048576", "7", "1048577",
       [](auto& c) { return static_cast<double>(c.socket.queue_messages); }},
      {"socket", "drop_limit", "1", "1000000000000", "0", "1000000000001",
       [](auto& c) { return static_cast<double>(c.socket.drop_limit); }},
  };
}

TEST(LoadConfig, EveryNumericKeyTakesTheEndsOfItsRangeAndRefusesBeyond) {
  TempDir dir;
  const auto path = dir / "range.toml";
  for (const RangeCase& rc : range_cases()) {
    SCOPED_TRACE(rc.section + "." + rc.key);
    for (const std::string& ok : {rc.lowest, rc.highest}) {
      spit(path, rc.extra + "[" + rc.section + "]\n" + rc.key + " = " + ok + "\n");
      const Config c = load_config(path.string());
      EXPECT_DOUBLE_EQ(
          rc.field(c),
          std::stod(ok.substr(0, 2) == "0x" ? std::to_string(std::stoi(ok, nullptr, 16)) : ok));
    }
    for (const std::string& bad : {rc.below, rc.above}) {
      spit(path, rc.extra + "[" + rc.section + "]\n" + rc.key + " = " + bad + "\n");
      const std::string e = error_of(path.string());
      const int line = rc.extra.empty() ? 2 : 4;
      EXPECT_TRUE(contains(e, path.string() + ":" + std::to_string(line) + ":" +
                                  std::to_string(rc.key.size() + 4) + ": [" + rc.section + "] " +
                                  rc.key + ": must be in ["))
          << e;
    }
  }
}

// A carrier's tilt limit is 0 (none) or a cap smaller than a hemisphere: anything else is
// refused at the key, naming the value; 0 and a limit just inside load.
TEST(LoadConfig, ReachableTiltOutsideZeroToNinetyIsRefusedAtTheKey) {
  TempDir dir;
  const auto path = dir / "tilt.toml";
  for (const std::string bad : {"-5", "90", "120", "0.0001e6"}) {
    SCOPED_TRACE(bad);
    spit(path, "[calibration]\nreachable_tilt_deg = " + bad + "\n");
    const std::string e = error_of(path.string());
    EXPECT_TRUE(contains(e, path.string() + ":2:22: [calibration] reachable_tilt_deg: must be 0 "
                                            "(every direction) or between 0 and 90 degrees, got "))
        << e;
  }
  spit(path, "[calibration]\nreachable_tilt_deg = \"15\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), "reachable_tilt_deg: must be a number"))
      << error_of(path.string());
  for (const double ok : {0.0, 0.5, 15.0, 89.5}) {
    spit(path, fmt::format("[calibration]\nreachable_tilt_deg = {}\n", ok));
    EXPECT_EQ(load_config(path.string()).calibration.reachable_tilt_deg, ok);
  }
  EXPECT_EQ(load_config("").calibration.reachable_tilt_deg, 0.0);
  // The hold a tilted pose is asked for: 10 s by default, refused outside 0.1..600 s.
  EXPECT_EQ(load_config("").calibration.reachable_hold_s, 10.0);
  EXPECT_EQ(asked_hold_s(load_config("").calibration), 1.0);  // no limit: still_s
  spit(path, "[calibration]\nreachable_tilt_deg = 15\nreachable_hold_s = 0\n");
  EXPECT_TRUE(
      contains(error_of(path.string()), path.string() + ":3:20: [calibration] reachable_hold_s"))
      << error_of(path.string());
}

// A "recalibrate" threshold below the "degraded" one would make the stronger verdict the
// easier one to reach: refused at the key that breaks the order (or at the one that is set).
TEST(LoadConfig, HealthRecalibrateSigmasBelowDegradedIsRefusedAtTheKey) {
  TempDir dir;
  const auto path = dir / "health.toml";
  spit(path, "[health]\ndegraded_sigmas = 4\nrecalibrate_sigmas = 3.5\n");
  EXPECT_TRUE(contains(error_of(path.string()),
                       path.string() + ":3:22: [health] recalibrate_sigmas: 3.5 is below "
                                       "degraded_sigmas (4)"))
      << error_of(path.string());
  spit(path, "[health]\ndegraded_sigmas = 7\n");  // above the default recalibrate (6)
  EXPECT_TRUE(contains(error_of(path.string()),
                       path.string() + ":2:19: [health] recalibrate_sigmas: 6 is below"))
      << error_of(path.string());
  spit(path, "[health]\ndegraded_sigmas = 7\nrecalibrate_sigmas = 7\n");
  EXPECT_EQ(load_config(path.string()).health.check.recalibrate_sigmas, 7.0);
}

TEST(LoadConfig, IntegerKeysAreRangeCheckedInTheirOwnTypeNotCutToInt) {
  TempDir dir;
  const auto path = dir / "wrap.toml";
  // 2^32 was taken as history 0 (every kept calibration deleted at the next save), 2^32 + 1
  // as max_clients 1.
  spit(path, "[calibration]\nhistory = 4294967296\n");
  EXPECT_TRUE(contains(error_of(path.string()),
                       path.string() + ":2:11: [calibration] history: must be in [0, 1000], got "
                                       "4294967296"))
      << error_of(path.string());
  spit(path, "[socket]\nmax_clients = 4294967297\n");
  EXPECT_TRUE(contains(error_of(path.string()), path.string() + ":2:15: [socket] max_clients"))
      << error_of(path.string());
  // Keys without a range of their own: the type's.
  spit(path, "[sim]\nseed = -1\n");
  EXPECT_TRUE(contains(error_of(path.string()), path.string() + ":2:8: [sim] seed: must not be"))
      << error_of(path.string());
  spit(path, "[sensor]\nrange_g = 4294967298\n");
  EXPECT_TRUE(contains(error_of(path.string()), path.string() + ":2:11: [sensor] range_g: "))
      << error_of(path.string());
  spit(path, "[sensor]\nrange_g = 4294967298\n");
  EXPECT_FALSE(contains(error_of(path.string()), "must be 2, 4, 8 or 16")) << "cut to 2 first";
}

TEST(LoadConfig, ChoicesAndSetsAreChecked) {
  TempDir dir;
  const auto path = dir / "choice.toml";
  spit(path, "[sensor]\nrange_g = 3\n");
  EXPECT_TRUE(contains(error_of(path.string()), ":2:11: [sensor] range_g: must be 2, 4, 8 or 16"));
  spit(path, "[sensor]\ndlpf_hz = 100\n");
  EXPECT_TRUE(contains(error_of(path.string()), "[sensor] dlpf_hz: must be 0 (automatic)"));
  spit(path, "[calibration]\nmodel = \"best\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), "\"best\" is not one of: auto, full"));
  spit(path, "[socket]\nmode = \"0999\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), ":2:8: [socket] mode: must be octal"));
  spit(path, "[socket]\nmode = 0o640\n");
  EXPECT_EQ(load_config(path.string()).socket.mode, 0640u);
  spit(path, "[logging]\nlevel = \"loud\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), "[logging] level"));
  spit(path, "[sensor]\nrate_hz = nan\n");
  EXPECT_TRUE(contains(error_of(path.string()), ":2:11: [sensor] rate_hz: must be in"));
  spit(path, "[sensor]\nrate_hz = \"fast\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), ":2:11: [sensor] rate_hz: must be a number"));
  spit(path, "[calibration]\nstate_directory = \"\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), "state_directory: must not be empty"));
  spit(path, "[sensor]\nrate_hz = 100\nspeed = 1\n");
  EXPECT_TRUE(contains(error_of(path.string()), ":3:1: unknown key 'speed' in [sensor]"));
  spit(path, "[sensors]\nrate_hz = 100\n");
  EXPECT_TRUE(contains(error_of(path.string()), "unknown section [sensors]"));
  spit(path, "[sim]\ntime_scale = 10\n");
  EXPECT_TRUE(contains(error_of(path.string()), ":2:14: [sim] time_scale applies only to"))
      << error_of(path.string());
}

TEST(LoadConfig, RateLimitsAreTheDriversOwn) {
  // The driver refuses 1-3 Hz; --check-config accepted them.
  EXPECT_TRUE(contains(error_of("", {"sensor.rate_hz=3"}), "must be in [4, 1000]"));
  EXPECT_EQ(load_config("", {"sensor.rate_hz=4"}).sensor.rate_hz,
            sensor::Mpu6050Config::kMinRateHz);
}

TEST(LoadConfig, UnknownSocketGroupIsRefusedAtItsPosition) {
  TempDir dir;
  const auto path = dir / "group.toml";
  spit(path, "[socket]\ngroup = \"accelcal-no-such-group\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), path.string() +
                                                    ":2:9: [socket] group: no group named "
                                                    "\"accelcal-no-such-group\""))
      << error_of(path.string());
}

TEST(LoadConfig, MissingSimTruthFileIsRefusedAtItsPosition) {
  TempDir dir;
  const auto path = dir / "truth.toml";
  spit(path,
       "[sensor]\nkind = \"sim\"\n[sim]\ntruth = \"" + (dir / "absent.json").string() + "\"\n");
  const std::string e = error_of(path.string());
  EXPECT_TRUE(contains(e, path.string() + ":4:9: [sim] truth: ")) << e;
  EXPECT_TRUE(contains(e, "absent.json")) << e;
  // A calibration in m/s^2 cannot be the chip's truth (it reports g).
  spit(dir / "mps2.json", calibration_text("mps2"));
  spit(path, "[sensor]\nkind = \"sim\"\n[sim]\ntruth = \"" + (dir / "mps2.json").string() + "\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), "must be a calibration in input units \"g\""))
      << error_of(path.string());
  // The gyro's truth in that file must be in rate units the chip's model can take.
  std::string with_gyro = calibration_text("g");
  with_gyro.pop_back();
  spit(dir / "gyro.json", with_gyro + R"(,"gyro":{"input_units":"counts","matrix":[[1,0,0],)"
                                      R"([0,1,0],[0,0,1]],"bias":[0,0,0]}})");
  spit(path, "[sensor]\nkind = \"sim\"\n[sim]\ntruth = \"" + (dir / "gyro.json").string() + "\"\n");
  EXPECT_TRUE(contains(error_of(path.string()), path.string() + ":4:9: [sim] truth: "))
      << error_of(path.string());
  EXPECT_TRUE(contains(error_of(path.string()), "input_units must be \"deg/s\" or \"rad/s\""))
      << error_of(path.string());
  // The real sensor never loads it.
  spit(path, "[sim]\ntruth = \"" + (dir / "absent.json").string() + "\"\n");
  EXPECT_EQ(error_of(path.string()), "no error");
}

TEST(SimGyroTruth, FromTheTruthFilesGyroObjectInDegOrRadPerSecondElseFromTheSeed) {
  TempDir dir;
  SimConfig sim;
  sim.seed = 5;
  const GyroCalibration drawn = sim_gyro_truth(sim);
  EXPECT_EQ(drawn.input_units, GyroUnits::kDegPerS);
  EXPECT_TRUE(drawn.matrix.isApprox(sim::random_mpu6050_gyro_error(5).matrix));
  // A truth file without a gyro object: still the seed's.
  spit(dir / "plain.json", calibration_text("g"));
  sim.truth = (dir / "plain.json").string();
  EXPECT_TRUE(sim_gyro_truth(sim).bias.isApprox(drawn.bias));
  // In rad/s: omega = M (r_rad - b_rad) = (M pi/180) (r_dps - b_rad 180/pi).
  std::string text = calibration_text("g");
  text.pop_back();
  spit(dir / "rad.json", text + R"(,"gyro":{"input_units":"rad/s","matrix":[[1.02,0,0],)"
                                R"([0,1,0],[0,0,1]],"bias":[0.1,0,0]}})");
  sim.truth = (dir / "rad.json").string();
  const GyroCalibration g = sim_gyro_truth(sim);
  EXPECT_EQ(g.input_units, GyroUnits::kDegPerS);
  EXPECT_NEAR(g.matrix(0, 0), 1.02 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(g.bias.x(), 0.1 * 180.0 / M_PI, 1e-9);
}

TEST(LoadConfig, ConfigThatIsNotARegularFileIsRefusedByType) {
  TempDir dir;
  EXPECT_TRUE(contains(error_of(dir.path().string()), "is a directory, not a regular file"))
      << error_of(dir.path().string());
  EXPECT_TRUE(contains(error_of("/dev/zero"), "/dev/zero: is a character device"))
      << error_of("/dev/zero");
  const auto fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_TRUE(contains(error_of(fifo.string()), "is a FIFO")) << "and does not block";
  EXPECT_TRUE(contains(error_of((dir / "absent.toml").string()), "cannot open"));
  const auto big = dir / "big.toml";
  spit(big, "# " + std::string(std::size_t{1} << 20, 'x') + "\n");
  EXPECT_TRUE(contains(error_of(big.string()), "larger than the limit of 1048576 bytes"))
      << error_of(big.string());
}

TEST(LoadConfig, GpioErrorsNameTheirRealPosition) {
  TempDir dir;
  const auto path = dir / "gpio.toml";
  spit(path, "[sensor]\nkind = \"sim\"\n[gpio.button]\nline = 17\nbias = \"sideways\"\n");
  const Config c = load_config(path.string());
  try {
    check_gpio_config(c);
    FAIL() << "bias \"sideways\" accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), path.string() + ":5:8")) << e.what();
  }
}

TEST(LoadConfig, OverrideErrorsNameTheOverrideNotTheFile) {
  TempDir dir;
  const auto path = dir / "base.toml";
  spit(path, "[sensor]\nkind = \"sim\"\nrate_hz = 100\n");
  const std::string e = error_of(path.string(), {"sensor.rate_hz=2"});
  EXPECT_TRUE(contains(e, "override 'sensor.rate_hz=2':1:16: [sensor] rate_hz: must be in")) << e;
  EXPECT_FALSE(contains(e, path.string())) << e;
  // An override replaces one key and keeps the file's others; bare words are strings.
  const Config c = load_config(path.string(), {"sensor.rate_hz=200", "sensor.bus=/dev/i2c-3"});
  EXPECT_EQ(c.sensor.rate_hz, 200.0);
  EXPECT_EQ(c.sensor.kind, "sim");
  EXPECT_EQ(c.sensor.bus, "/dev/i2c-3");
  EXPECT_TRUE(
      contains(error_of("", {"sensor.speed=1"}), "override 'sensor.speed=1':1:8: unknown key"))
      << error_of("", {"sensor.speed=1"});
  EXPECT_TRUE(contains(error_of("", {"rate_hz=1"}), "expected section.key=value"));
  EXPECT_TRUE(contains(error_of("", {"calibration.history=4294967296"}),
                       "override 'calibration.history=4294967296':1:21: [calibration] history"))
      << error_of("", {"calibration.history=4294967296"});
}

}  // namespace
}  // namespace accelcal::daemon
