// The objects accelcald sends on its socket, one struct per "class" (docs/protocol.md has the
// table of every field). A field that has no value is left out of the JSON, never null: the
// std::optional members say which fields those are.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace accelcal::protocol {

// Bumped: major on an incompatible change, minor when fields or classes are added.
inline constexpr int kProtocolMajor = 1;
inline constexpr int kProtocolMinor = 6;  // 1: WATCH shm, SAMPLE_RING; 2: HEALTH; 3: ?LEVEL, WATCH
                                          // tilt, ?HISTORY, ?RESTORE; 4: SAMPLE gyro, gyro_raw;
                                          // 5: HEALTH gyro_bias_dps; 6: WATCH binary 2 and shm 2
                                          // (ACS2 records with the gyro, ring version 2)

using Vector3 = std::array<double, 3>;

// Sent once on connect.
struct Version {
  std::string release;  // accelcald's version, e.g. "0.1.0"
  int proto_major = kProtocolMajor;
  int proto_minor = kProtocolMinor;
};

// One accelerometer reading.
struct Sample {
  std::uint64_t seq = 0;         // driver sequence number; gaps mean samples lost at the sensor
  std::int64_t t_mono_ns = 0;    // CLOCK_MONOTONIC of acquisition, ns
  double time_unix_s = 0.0;      // wall clock of acquisition, s since 1970
  Vector3 acc_mps2{};            // corrected acceleration (nominal scale when uncalibrated)
  std::optional<Vector3> raw_g;  // the driver's reading in nominal g (only for WATCH raw)
  std::optional<double> temp_c;
  // The gyro ([sensor] gyro = true): angular rate in rad/s, corrected with the stored
  // calibration's `gyro` object (nominal scale without one), and the driver's reading at the
  // nominal scale in rad/s (only for WATCH raw).
  std::optional<Vector3> gyro_rad_s;
  std::optional<Vector3> gyro_raw_rad_s;
  bool calibrated = false;  // false: acc uses the nominal scale, no stored calibration
  // Roll and pitch of `acc` (the carrier's, once levelled), degrees: the mean of the current
  // still hold; only while still and only for WATCH tilt.
  std::optional<double> roll_deg;
  std::optional<double> pitch_deg;
};

// In-service health (calib::HealthMonitor): a check of |a| against g over a still window
// outside calibration sessions; sent to watchers after each check and kept in STATUS.
struct Health {
  std::string verdict;       // "ok", "degraded", "recalibrate"
  std::string why;           // human readable
  double residual_mg = 0.0;  // |a| - g of the window's mean reading
  double spread_mg = 0.0;    // its expected 1-sigma spread
  std::optional<double> temp_c;
  std::optional<double> predicted_error_mg;  // of the calibration at temp_c
  std::uint64_t samples = 0;                 // in the window
  double time_unix_s = 0.0;                  // wall time of the window's end
  // With the gyro: the corrected rate's mean over the window (deg/s), the zero-rate offset the
  // gyro's calibration leaves while still (its drift since it was made).
  std::optional<Vector3> gyro_bias_dps;
};

// The daemon's state, answered to ?STATUS; and sent to watchers on every change.
struct Status {
  std::string state;        // "streaming", "calibrating", "solving"
  std::string sensor;       // "ok", "starting", "lost"
  std::string sensor_kind;  // "mpu6050", "sim"
  bool calibrated = false;
  double rate_hz = 0.0;  // configured output data rate
  std::uint64_t samples = 0;
  std::uint64_t sensor_errors = 0;  // failed bus transfers since start
  std::uint64_t sensor_resets = 0;  // times the driver had to reconfigure the chip
  int clients = 0;
  // Every counter of the sensor driver and of the socket server, by name (docs/protocol.md):
  // {"fifo_overflows", 0}, ... Sent as the objects "driver" and "server".
  std::vector<std::pair<std::string, std::uint64_t>> driver;
  std::vector<std::pair<std::string, std::uint64_t>> server;
  std::optional<double> predicted_error_mg;  // of the stored calibration
  std::optional<std::string> calibration_created_utc;
  // Why there is no calibration in use although one was stored (bad file moved aside, ...).
  std::optional<std::string> calibration_note;
  std::optional<std::string> message;  // last notable event, human readable
  std::optional<Health> health;        // the latest health check, once there is one
};

// Progress of a running calibration session.
struct CalProgress {
  // "started", "orientation" (a new distinct one), "hold" (progress of the current still
  // hold), "solution" (a running result), "solving" (final solve started), "notice"
  std::string event;
  std::size_t orientations = 0;  // distinct orientations collected
  std::size_t min_orientations = 3;
  double hold_progress = 0.0;                // 0..1 of the current still hold needed for a segment
  std::optional<double> predicted_error_mg;  // of the running solution, over all directions
  // A tilt-limited carrier ([calibration] reachable_tilt_deg): the predicted error over the
  // directions it can reach, and that limit.
  std::optional<double> reachable_predicted_error_mg;
  std::optional<double> reachable_tilt_deg;
  // Parameters of the running solution the data did not determine (they rest on the priors).
  std::optional<std::vector<std::string>> prior_dominated;
  std::optional<double> target_error_mg;
  std::optional<Vector3> gravity;           // direction of the latest orientation, unit
  std::optional<Vector3> next_orientation;  // gravity direction to hold next, unit
  std::optional<std::string> next_hint;     // the same as words ("+X up, tilt toward -Y")
  std::optional<double> elapsed_s;
  std::optional<std::string> message;
};

// The end of a session: the calibration (file schema) and whether it replaced the stored one.
struct CalResult {
  bool accepted = false;
  std::string reason;          // why rejected, or "stored" / "cancelled" / ...
  nlohmann::json calibration;  // the calibration file's JSON; null (left out) when none
};

// The stored calibration, answered to ?CALIBRATION;.
struct CalibrationInfo {
  nlohmann::json calibration;  // null (left out) when none is stored
  std::optional<std::string> path;
};

// One calibration the stored one replaced, in HISTORY (reply to ?HISTORY;).
struct HistoryItem {
  std::uint64_t number = 0;  // 1: the one replaced most recently; what ?RESTORE= takes
  std::string path;
  std::optional<std::string> created_utc;
  std::optional<double> predicted_error_mg;  // left out: unbounded
  std::optional<double> residual_rms_mg;
  std::uint64_t orientations = 0;
  std::optional<double> temp_c;      // mean temperature of its accepted holds
  std::optional<std::string> error;  // the file does not load: why (the other fields are absent)
};

// The calibrations the stored one replaced, most recent first.
struct History {
  std::vector<HistoryItem> entries;
};

// The client's watch settings, echoed after ?WATCH.
// Record versions, as ?WATCH's "binary" and "shm" ask for them (0: none; binary_sample.hpp).
inline constexpr int kBinaryRecordV1 = 1;  // ACS1, the accelerometer only ("binary":true)
inline constexpr int kBinaryRecordV2 = 2;  // ACS2, with the gyro ("binary":2, protocol 1.6)

struct Watch {
  bool enable = false;
  bool raw = false;  // include the driver reading (raw_g) in SAMPLE
  // Samples as binary records (binary_sample.hpp) instead of JSON: 0 no, kBinaryRecordV1 (WATCH
  // "binary":true, ACS1) or kBinaryRecordV2 ("binary":2, ACS2 with the gyro; protocol 1.6).
  int binary = 0;
  // Samples in a shared-memory ring (sample_ring.hpp), none on the socket: 0 no, 1 ("shm":true,
  // ring version 1, ACS1 records) or 2 ("shm":2, version 2, ACS2 records; protocol 1.6).
  int shm = 0;
  bool tilt = false;  // SAMPLE carries roll_deg / pitch_deg while the sensor is still (JSON)
};

// Answer to ?LEVEL: the request was taken ("waiting": hold the carrier still), or its outcome
// ("stored", "cleared"). A refusal is an ERROR.
struct Level {
  std::string event;  // "waiting", "stored", "cleared"
  std::optional<std::string> message;
  // The stored mounting (alignment.hpp MountAngles), degrees; with "stored".
  std::optional<double> roll_deg;
  std::optional<double> pitch_deg;
  std::optional<double> yaw_deg;
};

// The shared-memory sample ring (sample_ring.hpp), sent after WATCH with shm: the line carries
// the ring's memfd as SCM_RIGHTS ancillary data (Connection::take_received_fd()).
struct SampleRing {
  std::uint32_t capacity = 0;     // records (slots)
  std::uint32_t record_size = 0;  // bytes of one record: 56 (BinarySample)
  std::uint64_t bytes = 0;        // size of the shared memory file
};

// The client did not read fast enough: `dropped` samples were discarded since the last notice.
struct Overflow {
  std::uint64_t dropped = 0;
  std::uint64_t total_dropped = 0;
};

struct ErrorMessage {
  std::string message;
};

using Message = std::variant<Version, Sample, Status, CalProgress, CalResult, CalibrationInfo,
                             Watch, Overflow, ErrorMessage, SampleRing, Health, Level, History>;

// The "class" string of each message type, e.g. "CAL_PROGRESS".
const char* class_name(const Message& message);

}  // namespace accelcal::protocol
