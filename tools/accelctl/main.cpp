// accelctl: talks to accelcald over its Unix socket (docs/protocol.md).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <exception>
#include <iostream>

#include "accelcal/error.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  using namespace accelcal::accelctl;
  CLI::App app{"accelctl: status, samples and calibration of accelcald"};
  app.require_subcommand(1);
  Common common;
  const char* env_socket = std::getenv("ACCELCAL_SOCKET");
  common.socket_path = env_socket ? env_socket : "/run/accelcald/accelcald.sock";
  app.add_option("-s,--socket", common.socket_path, "accelcald's socket ($ACCELCAL_SOCKET)")
      ->capture_default_str();
  double timeout_s = 5.0;
  app.add_option("--timeout", timeout_s, "seconds to wait for a reply")->capture_default_str();
  app.footer(
      "Exit status: 0 ok, 1 failure or refused, 2 usage, 3 calibration rejected; health: 4 "
      "degraded, 5 recalibrate.");

  auto* status = app.add_subcommand("status", "the daemon's state, sensor and calibration");
  status->add_flag("--json", common.json, "print the STATUS object");

  double health_wait_s = 0.0;
  auto* health = app.add_subcommand(
      "health", "the latest in-service health check (|a| against g while the sensor is still)");
  health->add_flag("--json", common.json, "print the HEALTH object");
  health->add_option("--wait", health_wait_s, "wait up to this many seconds for a first check");

  bool raw = false, binary = false, shm = false, tilt = false;
  std::uint64_t count = 0;
  auto* watch = app.add_subcommand("watch", "print samples as they come");
  watch->add_flag("--raw", raw, "also the driver's reading in g");
  watch->add_flag("--json", common.json, "print the objects as they come");
  watch->add_flag("--binary", binary,
                  "use the compact binary stream (ACS2 records with the gyro from a 1.6 daemon)");
  watch->add_flag("--shm", shm, "read samples from the daemon's shared-memory ring")
      ->excludes("--binary");
  watch->add_option("-n,--count", count, "stop after N samples (0: until interrupted)");
  watch->add_flag("--tilt", tilt, "also roll and pitch (degrees) while the sensor is still")
      ->excludes("--binary")
      ->excludes("--shm");

  bool no_start = false;
  double max_wait_s = 3600.0;
  auto* calibrate = app.add_subcommand(
      "calibrate", "run a calibration session interactively (joins a running one)");
  calibrate->add_flag("--json", common.json, "print the final CAL_RESULT object only");
  calibrate->add_flag("--attach", no_start, "do not start a session: follow the running one");
  calibrate->add_option("--max-wait", max_wait_s, "give up after this many seconds");

  auto* finish = app.add_subcommand("finish", "end the running session and solve");
  auto* cancel = app.add_subcommand("cancel", "end the running session, keep the stored one");

  bool level_clear = false;
  std::string level_heading;
  double level_wait_s = 60.0;
  auto* level = app.add_subcommand(
      "level",
      "record the carrier resting level: publish acceleration in the carrier's frame (roll, "
      "pitch; --heading adds the yaw)");
  level->add_flag("--clear", level_clear, "remove the alignment (back to the chip's frame)");
  level
      ->add_option("--heading", level_heading,
                   "second pose: the carrier tilted (5 deg or more) with this end raised: +x, "
                   "-x, +y or -y; gives the yaw")
      ->check(CLI::IsMember({"+x", "-x", "+y", "-y"}))
      ->excludes("--clear");
  level->add_option("--max-wait", level_wait_s, "give up after this many seconds")
      ->capture_default_str();

  auto* show = app.add_subcommand("show", "the stored calibration");
  show->add_flag("--json", common.json, "print the calibration file's JSON");
  std::string truth;
  show->add_option(
      "--truth", truth,
      "simulator's true error (calibration JSON): print the achieved error against it");
  std::optional<double> show_temp_c;
  show->add_option("--temp", show_temp_c,
                   "with --truth: the achieved and predicted error at this sensor temperature, C")
      ->check(CLI::Range(-40.0, 85.0))
      ->needs("--truth");

  auto* history = app.add_subcommand(
      "history", "the calibrations the stored one replaced, most recent first (numbered)");
  history->add_flag("--json", common.json, "print the HISTORY object");
  std::uint64_t restore_number = 0;
  auto* restore = app.add_subcommand(
      "restore", "make a history entry the calibration in use (the current one becomes entry 1)");
  restore->add_option("number", restore_number, "the entry's number in `accelctl history`")
      ->required()
      ->check(CLI::PositiveNumber);

  std::string report_output, report_document;
  auto* report = app.add_subcommand(
      "report", "write the report of the stored calibration (HTML, figures; docs/report.md)");
  report->add_option("-o,--output", report_output, "the HTML file to write (atomically)");
  report->add_option("--json", report_document, "also write the report's numbers as JSON here");

  std::string file;
  double duration_s = 0.0;
  auto* record =
      app.add_subcommand("record", "write samples (raw, in g) as CSV for accelcal solve");
  record->add_option("file", file, "output CSV ('-' for stdout)")->required();
  record->add_option("-n,--count", count, "stop after N samples");
  record->add_option("-d,--duration", duration_s, "stop after this many seconds");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  common.timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  try {
    if (status->parsed())
      return cmd_status(common);
    if (health->parsed())
      return cmd_health(common, health_wait_s);
    if (watch->parsed())
      return cmd_watch(common, raw, binary, shm, count, tilt);
    if (level->parsed())
      return cmd_level(common, level_clear, level_heading, level_wait_s);
    if (calibrate->parsed())
      return cmd_calibrate(common, !no_start, max_wait_s);
    if (finish->parsed())
      return cmd_control(common, "FINISH");
    if (cancel->parsed())
      return cmd_control(common, "CANCEL");
    if (show->parsed())
      return cmd_show(common, truth, show_temp_c);
    if (history->parsed())
      return cmd_history(common);
    if (restore->parsed())
      return cmd_restore(common, restore_number);
    if (report->parsed())
      return cmd_report(common, report_output, report_document);
    if (record->parsed())
      return cmd_record(common, file, count, duration_s);
  } catch (const accelcal::Error& e) {
    std::cerr << "accelctl: " << e.what() << '\n';
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "accelctl: internal error: " << e.what() << '\n';
    return kExitFailure;
  }
  return kExitUsage;
}
