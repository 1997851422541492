// accelctl's subcommands, one function each; they return the exit status.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "protocol/messages.hpp"

namespace accelcal::accelctl {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // no daemon, connection lost, refused command
inline constexpr int kExitUsage = 2;
inline constexpr int kExitRejected = 3;  // calibrate: the result was not accepted
inline constexpr int kExitInterrupted = 130;

struct Common {
  std::string socket_path;
  std::chrono::milliseconds timeout{5000};  // for replies (not for watch / calibrate)
  bool json = false;
};

// Connects and asks ?CALIBRATION; (shared by show and report).
protocol::CalibrationInfo fetch_calibration(const Common& c);

// Connects and asks ?HISTORY; (shared by history and report).
protocol::History fetch_history(const Common& c);

int cmd_status(const Common& c);
// The latest health check (from STATUS; with wait_s > 0, waits that long for the first one).
// Exit 0 ok, 4 degraded, 5 recalibrate, 1 no check yet.
int cmd_health(const Common& c, double wait_s);
// The calibrations the stored one replaced; restore makes entry `number` the one in use.
int cmd_history(const Common& c);
int cmd_restore(const Common& c, std::uint64_t number);
// shm: samples from the daemon's shared-memory ring (SAMPLE_RING), other objects from the socket.
// tilt: SAMPLE carries the carrier's roll and pitch while still (JSON stream only).
int cmd_watch(const Common& c, bool raw, bool binary, bool shm, std::uint64_t count,
              bool tilt = false);
// ?LEVEL: records the carrier resting level (heading empty), the heading from the carrier
// tilted with its `heading` end raised ("+x", ...), or clears the alignment; waits for the
// daemon to report the outcome (it needs the carrier still for a few seconds).
int cmd_level(const Common& c, bool clear, const std::string& heading, double max_wait_s);
int cmd_calibrate(const Common& c, bool start, double max_wait_s);
int cmd_control(const Common& c, const std::string& command);  // "FINISH", "CANCEL", "CALIBRATE"
// truth_file: a simulated sensor's true error (calibration JSON): also prints the error the
// stored calibration achieves against it, over all directions.
// `temp_c`: the achieved error against the truth at that sensor temperature (with --truth).
int cmd_show(const Common& c, const std::string& truth_file, std::optional<double> temp_c);
// The report of the stored calibration (its kept holds included) as HTML in `output`, and/or
// its numbers as JSON in `document`.
int cmd_report(const Common& c, const std::string& output, const std::string& document);
int cmd_record(const Common& c, const std::string& file, std::uint64_t count, double duration_s);

}  // namespace accelcal::accelctl
