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
  }
}

TEST(DaemonGyro, WithoutTheGyroKeySamplesHaveNoGyroFields) {
  TempDir dir;
  DaemonProcess daemon{dir.path(), fast_sim_config(dir.path())};
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const Means m = watch_means(daemon);
  EXPECT_EQ(m.with_gyro, 0);
  EXPECT_EQ(m.with_raw, 0);
}

}  // namespace
}  // namespace accelcal::test
