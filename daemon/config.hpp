// accelcald's configuration: every key of config/accelcald.toml (which documents them and
// their defaults) as one struct per TOML table. Loading reports a bad file, key or value as
// "file:line:col: what is wrong" through accelcal::Error.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "calib/health_monitor.hpp"
#include "calib/service_refinement.hpp"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace accelcal::daemon {

struct SensorConfig {
  std::string kind = "mpu6050";  // "mpu6050" (i2c-dev) or "sim" (register-level simulated chip)
  std::string bus = "/dev/i2c-1";
  int address = 0x68;
  int range_g = 2;         // 2, 4, 8, 16
  int dlpf_hz = 0;         // low-pass bandwidth 184, 94, 44, 21, 10, 5; 0: the widest below rate/2
  double rate_hz = 100.0;  // output data rate (timer period)
  bool fifo = true;        // read through the chip's FIFO (false: the data registers)
  double poll_hz = 0.0;    // how often the driver is polled; 0: the driver's choice
  // The gyro: read with the accelerometer (14-byte FIFO frames), SAMPLE carries `gyro`.
  bool gyro = false;
  int gyro_range_dps = 500;  // 250, 500, 1000, 2000 (a hand's turn passes 250 deg/s)
};

// A fault the simulated chip injects (tests): the chip stops answering at `at_s` (simulated
// seconds since start) for `duration_s`, then comes back with its registers reset.
struct SimFault {
  std::string kind = "disconnect";  // "disconnect"
  double at_s = 0.0;
  double duration_s = 1.0;
};

struct SimConfig {
  std::string truth;  // calibration JSON of the true error; empty: random MPU6050-like error
  std::uint64_t seed = 1;
  double noise_g = 0.0035;
  double gyro_noise_dps = 0.005;  // gyro rate noise density, deg/s/sqrt(Hz) (MPU6050 datasheet)
  // What the simulated operator does: "guided" (follows the daemon's next-best orientation),
  // "faces" (the six faces), "random" (random poses), "still" (lies flat, never moves).
  std::string operator_mode = "guided";
  int poses = 9;  // for "random"; for "guided" the number of poses before it stops turning
  double hold_s = 3.0;
  double turn_s = 1.5;
  bool hand_held = false;  // tremor and wobble instead of a table
  // Simulated seconds per real second: > 1 runs the operator and the sample clock faster
  // (tests); 1 keeps the real clock.
  double time_scale = 1.0;
  std::vector<SimFault> faults;
  // Temperature: the true error's temperature coefficients ("none", or "datasheet": drawn within
  // the MPU6050 datasheet from the seed, reference 25 C), and the die temperature from power-on
  // ("constant" temp_start_c, "ramp" to temp_end_c over temp_ramp_s, "warm-up" with temp_tau_s).
  std::string temperature_coefficients = "none";
  std::string temperature_profile = "warm-up";
  double temp_start_c = 25.0;
  double temp_end_c = 32.0;
  double temp_tau_s = 300.0;
  double temp_ramp_s = 600.0;
  // How the chip is mounted in its carrier (ZYX: sensor-from-carrier is the transpose of
  // Rz(yaw) Ry(pitch) Rx(roll)); the operator's poses are the carrier's. `accelctl level` finds
  // roll and pitch back.
  double mount_roll_deg = 0.0;
  double mount_pitch_deg = 0.0;
  double mount_yaw_deg = 0.0;
  // A carrier that tilts at most this far from lying level (a vehicle): a pose beyond it is held
  // at the nearest reachable one. 0: every direction.
  double max_tilt_deg = 0.0;
  // Between sessions the carrier "still" lies flat, or keeps "moving" (a vehicle on the road:
  // short stops between turns, never still for a second).
  std::string idle = "still";
};

struct CalibrationConfig {
  std::string model = "auto";  // auto, full, bias-scale, paper
  int min_orientations = 3;
  double distinct_angle_deg = 10.0;  // orientations closer than this are merged
  double still_s = 1.0;              // still time a hold needs to count
  double target_error_mg = 1.0;      // the session ends when the prediction reaches it; 0: never
  int max_orientations = 24;         // the session ends when reached
  double timeout_s = 600.0;
  bool start_when_uncalibrated = true;  // start a session at start-up if none is stored
  std::optional<double> gravity_mps2;   // explicit local gravity, or:
  std::optional<double> latitude_deg;   // WGS-84 normal gravity from latitude and height
  double height_m = 0.0;
  std::string state_directory = "/var/lib/accelcald";
  int history = 5;  // previous calibrations kept
  // Quality gate (besides the solver's own): a result is stored only if it passes.
  double max_residual_rms_mg = 20.0;
  double max_predicted_error_mg = 10.0;
  // A carrier that tilts at most this far from its resting up (docs/solver.md#tilt-limited-
  // carriers): guidance proposes only reachable poses, the target and max_predicted_error_mg
  // apply to the predicted error over them, and the session ends when more would not help.
  // 0: every direction is reachable.
  double reachable_tilt_deg = 0.0;
  // On such a carrier, how long each pose should be held (what the hold progress counts to): a
  // pose tilted by t sees the horizontal offsets through sin(t) only, so its information per
  // second is sin^2(t) of a face's (1/15 at 15 degrees), and longer holds make up for it.
  double reachable_hold_s = 10.0;
  // `accelctl level`: the still time the level (or heading) pose needs, and how long to wait
  // for it before refusing (the carrier is moving).
  double level_still_s = 5.0;
  double level_timeout_s = 30.0;
};

// The still time a session asks of each hold (hold_progress counts to it): `still_s`, or on a
// tilt-limited carrier `reachable_hold_s` when longer. A shorter hold still counts.
double asked_hold_s(const CalibrationConfig& c);

// [health]: the in-service check outside sessions (docs/detector.md#in-service-health); the
// meaning of each figure is calib::HealthOptions'.
struct HealthConfig {
  bool enabled = true;
  // The check's own options (window_s, degraded_sigmas, recalibrate_sigmas,
  // recalibrate_windows, max_predicted_error_mg): the library's type and defaults, so the
  // daemon's defaults cannot drift from the library's.
  calib::HealthOptions check;
  // In-service refinement (docs/detector.md#in-service-refinement): still windows that add a
  // direction or a temperature bucket are kept, and a re-solve replaces the stored calibration
  // when it predicts refine_min_improvement less where the sensor now is.
  bool refine = true;
  double refine_temp_bucket_c = calib::RefineOptions{}.temp_bucket_c;
  double refine_min_improvement = calib::RefineOptions{}.min_improvement;
};

struct SocketConfig {
  std::string path = "/run/accelcald/accelcald.sock";
  unsigned mode = 0660;
  std::string group;  // owner group of the socket; its members may calibrate. Empty: root only
  int max_clients = 128;
  std::size_t max_line = 4096;       // longest command accepted, bytes
  std::size_t queue_messages = 512;  // per-client queue; samples beyond are dropped
  std::uint64_t drop_limit = 5000;   // a client that loses this many in a row is disconnected
  bool io_uring = true;              // batch client writes through io_uring where available
};

struct LoggingConfig {
  std::string level = "info";  // trace, debug, info, warn, error
};

struct Config {
  std::string source;  // file it was read from ("" = built-in defaults)
  SensorConfig sensor;
  SimConfig sim;
  CalibrationConfig calibration;
  HealthConfig health;
  SocketConfig socket;
  LoggingConfig logging;
  // The [gpio] table as parsed (with its source positions), for daemon/gpio to read; null
  // when the file has none.
  std::shared_ptr<const toml::table> gpio;

  // The local gravity the calibration uses (explicit, from latitude, or standard).
  double gravity() const;
};

// Reads `path` (empty: defaults only) and applies `overrides` ("section.key=value", value in
// TOML syntax; bare words are taken as strings). Throws accelcal::Error "file:line:col: ...".
// Throws io::FormatError for a `path` that is no regular file or is larger than
// io::kMaxConfigFileBytes.
Config load_config(const std::string& path, const std::vector<std::string>& overrides = {});

// The same for the text of a file already read (`source` names it in messages; empty: no
// file, `text` is ignored). The fuzz harness's entry.
Config parse_config(std::string_view text, const std::string& source,
                    const std::vector<std::string>& overrides = {});

}  // namespace accelcal::daemon
