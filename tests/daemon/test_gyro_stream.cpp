// The gyro on the socket ([sensor] gyro = true, issue 14 item 4) against the real daemon on the
// simulated chip: SAMPLE carries `gyro` and, with raw, `gyro_raw` (rad/s); lying still the raw
// reading is the simulator's true zero-rate offset, and a stored calibration whose `gyro`
// object is the true correction brings `gyro` to zero.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <fstream>
#include <numbers>
#include <string>

#include "common/files.hpp"
#include "daemon_process.hpp"
#include "io/calibration_json.hpp"
#include "io/gyro_calibration_json.hpp"
#include "protocol/codec.hpp"
#include "sim/gyro_model.hpp"
#include "sim/sensor_model.hpp"

namespace accelcal::test {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kSamples = 400;

std::string gyro_config(const std::filesystem::path& dir) {
  std::string config = fast_sim_config(dir);
  config.replace(config.find("[sensor]\n"), 9, "[sensor]\ngyro = true\n");
  return config;
}

struct Means {
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_raw = Eigen::Vector3d::Zero();
  int with_gyro = 0;
  int with_raw = 0;
};

// The first health check's gyro_bias_dps (the still sensor's corrected rate over a window).
std::optional<protocol::Vector3> health_gyro_bias(DaemonProcess& daemon) {
  auto c = daemon.connect();
  c.send_line("?WATCH;\n");
  const auto h = wait_for<protocol::Health>(c, 10s);
  EXPECT_TRUE(h) << daemon.log();
  return h ? h->gyro_bias_dps : std::nullopt;
}

Means watch_means(DaemonProcess& daemon) {
  auto c = daemon.connect();
  c.send_line("?WATCH={\"raw\":true};\n");
  EXPECT_TRUE(wait_for<protocol::Watch>(c, 5s));
  Means m;
  for (int i = 0; i < kSamples; ++i) {
    const auto s = wait_for<protocol::Sample>(c, 5s);
    if (!s)
      break;
    if (s->gyro_rad_s) {
      ++m.with_gyro;
      m.gyro += Eigen::Vector3d((*s->gyro_rad_s)[0], (*s->gyro_rad_s)[1], (*s->gyro_rad_s)[2]);
    }
    if (s->gyro_raw_rad_s) {
      ++m.with_raw;
      m.gyro_raw += Eigen::Vector3d((*s->gyro_raw_rad_s)[0], (*s->gyro_raw_rad_s)[1],
                                    (*s->gyro_raw_rad_s)[2]);
    }
  }
  m.gyro /= std::max(1, m.with_gyro);
  m.gyro_raw /= std::max(1, m.with_raw);
  return m;
}

TEST(DaemonGyro, StillSensorReadsTheTrueZeroRateOffsetAndTheTrueCorrectionZeroesIt) {
  // fast_sim_config: seed 7, 100 Hz; the sensor lies flat and still (no session).
  const GyroCalibration truth = sim::random_mpu6050_gyro_error(7);
  // Noise 0.005 deg/s/sqrt(Hz) at 100 Hz: 0.05 deg/s per sample, 0.0025 over 400; the counts'
  // step at +-500 deg/s is 1/65.5 deg/s. 0.02 deg/s is 8 sigma.
  const double tol = 0.02 * kDeg;
  {
    TempDir dir;
    DaemonProcess daemon{dir.path(), gyro_config(dir.path())};
    ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
    const Means m = watch_means(daemon);
    ASSERT_EQ(m.with_gyro, kSamples) << daemon.log();
    ASSERT_EQ(m.with_raw, kSamples);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(m.gyro_raw[axis], truth.bias[axis] * kDeg, tol) << "axis " << axis;
      // No gyro calibration stored: the nominal scale.
      EXPECT_NEAR(m.gyro[axis], m.gyro_raw[axis], 1e-9) << "axis " << axis;
    }
    // The health check reports the zero-rate offset left: here all of it (deg/s).
    const auto bias = health_gyro_bias(daemon);
    ASSERT_TRUE(bias) << daemon.log();
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_NEAR((*bias)[static_cast<std::size_t>(axis)], truth.bias[axis], 0.02) << axis;
  }
  {
    // The true correction stored, in counts at +-500 deg/s:
    // w = M_dps (counts / 65.5 - b) = (M_dps / 65.5) (counts - 65.5 b).
    TempDir dir;
    std::filesystem::create_directories(dir.path() / "state");
    GyroCalibration in_counts = truth;
    in_counts.input_units = GyroUnits::kCounts;
    in_counts.matrix = truth.matrix / 65.5;
    in_counts.bias = truth.bias * 65.5;
    nlohmann::ordered_json doc = io::calibration_to_json(sim::random_mpu6050_error(7));
    doc["gyro"] = io::gyro_calibration_to_json(in_counts);
    std::ofstream(dir.path() / "state" / "calibration.json") << io::json_to_text(doc);
    DaemonProcess daemon{dir.path(), gyro_config(dir.path())};
    ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
    const Means m = watch_means(daemon);
    ASSERT_EQ(m.with_gyro, kSamples) << daemon.log();
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(m.gyro[axis], 0.0, tol) << "axis " << axis;
      EXPECT_NEAR(m.gyro_raw[axis], truth.bias[axis] * kDeg, tol) << "axis " << axis;
    }
    // Calibrated with the truth: nothing left but the noise of a 10 s mean.
    const auto bias = health_gyro_bias(daemon);
    ASSERT_TRUE(bias) << daemon.log();
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_NEAR((*bias)[static_cast<std::size_t>(axis)], 0.0, 0.02) << axis;
  }
}

TEST(DaemonGyro, WithoutTheGyroKeySamplesHaveNoGyroFields) {
  TempDir dir;
  DaemonProcess daemon{dir.path(), fast_sim_config(dir.path())};
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const Means m = watch_means(daemon);
  EXPECT_EQ(m.with_gyro, 0);
  EXPECT_EQ(m.with_raw, 0);
  EXPECT_FALSE(health_gyro_bias(daemon).has_value());
}

// Issue 14 item 4: a session with the gyro on calibrates it from the operator's turns (the
// simulator knows the truth), stores it with the accelerometer, and serves it; a later session
// without the gyro keeps that gyro object (CalibrationStore::replace used to drop it).
std::string session_config(const std::filesystem::path& dir, bool gyro) {
  std::string config = gyro ? gyro_config(dir) : fast_sim_config(dir);
  config.replace(config.find("[sim]\n"), 6, "[sim]\nposes = 12\n");
  config.replace(config.find("[calibration]\n"), 14, "[calibration]\nmax_orientations = 10\n");
  return config;
}

protocol::CalResult run_session(DaemonProcess& daemon) {
  EXPECT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  c.send_line("?CALIBRATE;\n");
  const auto result = wait_for<protocol::CalResult>(c, 120s);
  EXPECT_TRUE(result) << daemon.log();
  return result.value_or(protocol::CalResult{});
}

TEST(DaemonGyro, ASessionCalibratesTheGyroAndALaterOneWithoutItKeepsIt) {
  const GyroCalibration truth = sim::random_mpu6050_gyro_error(7);  // fast_sim_config's seed
  TempDir dir;
  const std::filesystem::path file = dir.path() / "state" / "calibration.json";
  nlohmann::ordered_json first_gyro;
  {
    DaemonProcess daemon{dir.path(), session_config(dir.path(), true)};
    const protocol::CalResult result = run_session(daemon);
    ASSERT_TRUE(result.accepted) << result.reason << daemon.log();
    EXPECT_NE(result.reason.find("; gyro "), std::string::npos) << result.reason;
    ASSERT_TRUE(result.calibration.contains("gyro")) << result.reason;
    const auto stored = io::load_gyro_calibration(file);
    ASSERT_TRUE(stored.has_value());
    EXPECT_EQ(stored->input_units, GyroUnits::kDegPerS);
    // The targets (0.1 %, 0.01 deg/s) at 100 Hz, the guided operator, 10 orientations.
    // Seen: 4.2-4.7e-4 and 0.0003-0.0006 deg/s; with the samples timed by their stamps instead
    // of the chip's clock (session_solver.cpp), 4.3e-3.
    const double matrix_error = (stored->matrix - truth.matrix).cwiseAbs().maxCoeff() / kDeg;
    const double bias_error = (stored->bias - truth.bias).cwiseAbs().maxCoeff();
    EXPECT_LT(matrix_error, 1e-3);
    EXPECT_LT(bias_error, 0.01);
    const auto quality = result.calibration["gyro"]["quality"];
    std::printf(
        "daemon session gyro: matrix error %.2e, bias error %.5f deg/s, %d turns, "
        "%.4f deg rms\n",
        matrix_error, bias_error, quality.value("pairs", -1),
        quality.value("residual_rms_deg", -1.0));
    // Served from now on: the still sensor's corrected rate is zero.
    const Means m = watch_means(daemon);
    ASSERT_EQ(m.with_gyro, kSamples);
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_NEAR(m.gyro[axis], 0.0, 0.02 * kDeg) << "axis " << axis;
    first_gyro = nlohmann::ordered_json::parse(test::slurp(file)).at("gyro");
  }
  {
    DaemonProcess daemon{dir.path(), session_config(dir.path(), false)};
    const protocol::CalResult result = run_session(daemon);
    ASSERT_TRUE(result.accepted) << result.reason << daemon.log();
    EXPECT_EQ(result.reason.find("gyro"), std::string::npos) << result.reason;
    const auto doc = nlohmann::ordered_json::parse(test::slurp(file));
    ASSERT_TRUE(doc.contains("gyro")) << "a session without the gyro erased it";
    EXPECT_EQ(doc.at("gyro"), first_gyro);
    EXPECT_NE(daemon.log().find("the stored gyro calibration is kept"), std::string::npos);
  }
}

}  // namespace
}  // namespace accelcal::test
