#include "commands.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <span>

#include "accelcal/error.hpp"
#include "calib/error_metric.hpp"
#include "format.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/sample_writer.hpp"
#include "protocol/codec.hpp"
#include "protocol/command.hpp"
#include "protocol/connection.hpp"
#include "protocol/sample_ring.hpp"
#include "protocol/sample_time.hpp"

namespace accelcal::accelctl {

namespace {

using namespace std::chrono_literals;
using protocol::Command;
using protocol::CommandKind;
using protocol::Connection;

std::atomic<bool> g_interrupted{false};

void on_sigint(int) {
  g_interrupted = true;
}

void catch_interrupts() {
  struct sigaction sa {};
  sa.sa_handler = on_sigint;  // no SA_RESTART: poll() returns EINTR and the loops look
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

Connection connect(const Common& c, protocol::Version* greeting = nullptr) {
  Connection connection = Connection::connect(c.socket_path);
  // The daemon greets with VERSION; anything else first means this is not accelcald.
  auto version = connection.read_until<protocol::Version>(c.timeout);
  if (!version)
    throw Error(c.socket_path, "no VERSION greeting: is this accelcald's socket?");
  if (greeting != nullptr)
    *greeting = *version;
  return connection;
}

Command command(CommandKind kind) {
  Command cmd;
  cmd.kind = kind;
  return cmd;
}

Command watch_command(bool raw, int binary) {
  Command cmd = command(CommandKind::kWatch);
  cmd.watch = {true, raw, binary};
  return cmd;
}

// The reply to a command: the first object of class T, or an ERROR (thrown).
template <typename T>
T reply(Connection& connection, const Common& c) {
  const auto deadline = std::chrono::steady_clock::now() + c.timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto message = connection.read(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!message)
      break;
    if (auto* error = std::get_if<protocol::ErrorMessage>(&*message))
      throw Error("accelcald", error->message);
    if (auto* wanted = std::get_if<T>(&*message))
      return std::move(*wanted);
  }
  throw Error(c.socket_path, "no reply from accelcald within the timeout");
}

// Prints a message as `watch` shows it; true if it was a sample.
bool print_watched(const Common& c, const protocol::Message& message) {
  const auto* sample = std::get_if<protocol::Sample>(&message);
  if (sample != nullptr) {
    std::cout << (c.json ? protocol::encode(*sample) : format_sample(*sample) + "\n");
  } else if (c.json) {
    std::cout << protocol::encode(message);
  } else if (auto* status = std::get_if<protocol::Status>(&message)) {
    if (status->message)
      std::cout << "# " << status->state << ", sensor " << status->sensor << ": "
                << *status->message << "\n";
  } else if (auto* progress = std::get_if<protocol::CalProgress>(&message)) {
    if (progress->event != "hold")
      std::cout << "# " << format_progress(*progress) << "\n";
  } else if (auto* overflow = std::get_if<protocol::Overflow>(&message)) {
    std::cout << "# " << overflow->dropped << " samples dropped (reading too slowly)\n";
  } else if (auto* result = std::get_if<protocol::CalResult>(&message)) {
    std::cout << "# calibration " << (result->accepted ? "accepted" : "not accepted") << ": "
              << result->reason << "\n";
  }
  std::cout.flush();
  return sample != nullptr;
}

// watch --shm: the daemon answers WATCH and SAMPLE_RING with the ring's memfd; samples then
// come from the ring (none on the socket), every other object still on the socket.
int watch_ring(const Common& c, Connection& connection, int record_version, bool raw,
               std::uint64_t count) {
  Command cmd = watch_command(raw, 0);
  cmd.watch.shm = record_version;
  connection.send(cmd);
  if (!reply<protocol::Watch>(connection, c).shm)
    throw Error("accelcald",
                "did not grant shm (a protocol 1.0 daemon, or it could not make the "
                "ring: see its log); watch without --shm");
  const auto offered = reply<protocol::SampleRing>(connection, c);
  auto fd = connection.take_received_fd();
  if (!fd)
    throw Error("accelcald SAMPLE_RING", "came without its file descriptor");
  protocol::SampleRingReader ring(std::move(*fd));
  if (ring.capacity() != offered.capacity)
    throw Error("accelcald SAMPLE_RING",
                fmt::format("capacity {} but the ring has {}", offered.capacity, ring.capacity()));
  std::uint64_t seen = 0;
  std::uint64_t lost_told = 0;
  auto done = [&] { return g_interrupted || (count != 0 && seen >= count); };
  while (!done()) {
    // A short wait, then everything already there, then the socket's other objects.
    for (auto record = ring.next(100ms); record && !done(); record = ring.next(0ms)) {
      auto sample = protocol::from_binary(std::as_bytes(std::span(&*record, 1)));
      if (!sample)
        throw Error("accelcald sample ring", "record with a wrong magic");
      if (!raw) {
        sample->raw_g.reset();
        sample->gyro_raw_rad_s.reset();
      }
      sample->time_unix_s = protocol::wall_time_s(sample->t_mono_ns);  // a record has none
      print_watched(c, *sample);
      ++seen;
    }
    if (ring.lost() != lost_told) {
      std::cout << "# " << ring.lost() - lost_told << " samples lost (reading too slowly)\n";
      lost_told = ring.lost();
    }
    try {
      while (auto message = connection.read(0ms))
        print_watched(c, *message);
    } catch (const SystemError&) {
      if (g_interrupted)
        break;
      throw;
    }
  }
  return g_interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

int cmd_status(const Common& c) {
  Connection connection = connect(c);
  connection.send(command(CommandKind::kStatus));
  const protocol::Status status = reply<protocol::Status>(connection, c);
  std::cout << (c.json ? protocol::encode(status) : format_status(status));
  return kExitOk;
}

int cmd_health(const Common& c, double wait_s) {
  Connection connection = connect(c);
  connection.send(command(CommandKind::kStatus));
  std::optional<protocol::Health> health = reply<protocol::Status>(connection, c).health;
  if (!health && wait_s > 0.0) {
    connection.send(watch_command(false, 0));
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(std::lround(wait_s * 1000));
    while (!health && std::chrono::steady_clock::now() < deadline) {
      const auto message = connection.read(200ms);
      if (message)
        if (const auto* h = std::get_if<protocol::Health>(&*message))
          health = *h;
    }
  }
  if (!health) {
    std::cerr << "accelctl: no health check yet (one comes after "
                 "[health]-window seconds of the sensor lying still outside a session)\n";
    return kExitFailure;
  }
  std::cout << (c.json ? protocol::encode(*health) : format_health(*health) + "\n");
  return health->verdict == "ok" ? kExitOk : health->verdict == "degraded" ? 4 : 5;
}

int cmd_watch(const Common& c, bool raw, bool binary, bool shm, std::uint64_t count, bool tilt) {
  catch_interrupts();
  protocol::Version daemon;
  Connection connection = connect(c, &daemon);
  if (shm)
    return watch_ring(c, connection, protocol::record_version_for(daemon), raw, count);
  Command watch = watch_command(raw, binary ? protocol::record_version_for(daemon) : 0);
  watch.watch.tilt = tilt;
  connection.send(watch);
  std::uint64_t seen = 0;
  while (!g_interrupted && (count == 0 || seen < count)) {
    std::optional<protocol::Message> message;
    try {
      message = connection.read(500ms);
    } catch (const SystemError& e) {
      if (g_interrupted)
        break;
      throw;
    }
    if (auto* sample = message ? std::get_if<protocol::Sample>(&*message) : nullptr;
        sample != nullptr && binary)
      sample->time_unix_s = protocol::wall_time_s(sample->t_mono_ns);  // a record has none
    if (message && print_watched(c, *message))
      ++seen;
  }
  return g_interrupted ? kExitInterrupted : kExitOk;
}

int cmd_control(const Common& c, const std::string& name) {
  Connection connection = connect(c);
  connection.send_line("?" + name + ";\n");
  const protocol::Status status = reply<protocol::Status>(connection, c);
  std::cout << "accelctl: " << name << " done; now " << status.state << "\n";
  return kExitOk;
}

int cmd_level(const Common& c, bool clear, const std::string& heading, double max_wait_s) {
  Command cmd = command(CommandKind::kLevel);
  if (clear) {
    cmd.level.step = protocol::LevelRequest::Step::kClear;
  } else if (!heading.empty()) {
    const auto axis = raised_axis_from_string(heading);
    if (!axis)
      throw Error("--heading",
                  "expected the raised end: +x, -x, +y or -y, got \"" + heading + "\"");
    cmd.level.step = protocol::LevelRequest::Step::kHeading;
    cmd.level.raised = *axis;
  }
  Connection connection = connect(c);
  connection.send(cmd);
  const protocol::Level first = reply<protocol::Level>(connection, c);
  if (first.event == "waiting") {
    std::cerr << "accelctl: " << first.message.value_or("waiting") << "\n";
    Common wait = c;
    wait.timeout = std::chrono::milliseconds(static_cast<long>(max_wait_s * 1000));
    const protocol::Level done = reply<protocol::Level>(connection, wait);
    std::cout << "accelctl: " << done.message.value_or(done.event) << "\n";
  } else {
    std::cout << "accelctl: " << first.message.value_or(first.event) << "\n";
  }
  return kExitOk;
}

protocol::CalibrationInfo fetch_calibration(const Common& c) {
  Connection connection = connect(c);
  connection.send(command(CommandKind::kCalibration));
  return reply<protocol::CalibrationInfo>(connection, c);
}

protocol::History fetch_history(const Common& c) {
  Connection connection = connect(c);
  connection.send(command(CommandKind::kHistory));
  return reply<protocol::History>(connection, c);
}

int cmd_history(const Common& c) {
  const protocol::History history = fetch_history(c);
  if (c.json) {
    std::cout << protocol::encode(history);
    return kExitOk;
  }
  std::cout << format_history(history);
  return kExitOk;
}

int cmd_restore(const Common& c, std::uint64_t number) {
  Connection connection = connect(c);
  Command cmd = command(CommandKind::kRestore);
  cmd.restore_number = number;
  connection.send(cmd);
  const protocol::Status status = reply<protocol::Status>(connection, c);
  std::cout << fmt::format("accelctl: history entry {} restored; {}\n", number,
                           status.predicted_error_mg ? fmt::format("predicted error {:.3f} mg",
                                                                   *status.predicted_error_mg)
                                                     : std::string("predicted error unbounded"));
  std::cout << "accelctl: the calibration it replaced is now history entry 1 (accelctl restore 1 "
               "undoes this)\n";
  return kExitOk;
}

int cmd_show(const Common& c, const std::string& truth_file, std::optional<double> temp_c) {
  const protocol::CalibrationInfo info = fetch_calibration(c);
  if (c.json) {
    if (info.calibration.is_null())
      throw Error("accelcald", "no calibration stored");
    std::cout << info.calibration.dump(2) << "\n";
    return kExitOk;
  }
  if (info.path)
    std::cout << "file:       " << *info.path << "\n";
  std::cout << format_calibration(info.calibration);
  if (info.calibration.is_null())
    return kExitFailure;
  if (!truth_file.empty()) {
    const Calibration truth = io::load_calibration(truth_file);
    const Calibration stored = io::calibration_from_json(info.calibration, "CALIBRATION");
    const Calibration uncorrected = Calibration::nominal(InputUnits::kG, truth.gravity_mps2);
    if (temp_c) {
      // Both at the sensor's temperature: the truth's drift against the calibration's model
      // of it (none: its reference-temperature correction) and its own prediction there.
      std::cout << fmt::format(
          "vs truth:   achieved RMS error {:.3f} mg over all directions at {:g} C (predicted "
          "{:.3f} mg there; uncorrected {:.1f} mg)\n",
          calib::achieved_rms_error_mg(stored, truth, *temp_c), *temp_c,
          stored.predicted_rms_error_mg(*temp_c),
          calib::achieved_rms_error_mg(uncorrected, truth, *temp_c));
    } else {
      std::cout << fmt::format(
          "vs truth:   achieved RMS error {:.3f} mg over all directions (predicted {:.3f} mg; "
          "uncorrected {:.1f} mg)\n",
          calib::achieved_rms_error_mg(stored, truth), stored.quality.predicted_rms_error_mg,
          calib::achieved_rms_error_mg(uncorrected, truth));
      if (const auto& r = stored.reachable; r && std::isfinite(r->predicted_rms_error_mg)) {
        std::cout << fmt::format(
            "vs truth:   achieved RMS error {:.3f} mg over the reachable directions (predicted "
            "{:.3f} mg{})\n",
            calib::achieved_reachable_rms_error_mg(stored, truth,
                                                   std::numeric_limits<double>::quiet_NaN()),
            r->predicted_rms_error_mg,
            std::isfinite(r->predicted_bound_mg)
                ? fmt::format(", 90 % below {:.3f} mg", r->predicted_bound_mg)
                : std::string());
      }
    }
  }
  return kExitOk;
}

int cmd_record(const Common& c, const std::string& file, std::uint64_t count, double duration_s) {
  catch_interrupts();
  std::ofstream file_out;
  std::ostream* out = &std::cout;
  if (file != "-") {
    file_out.open(file);
    if (!file_out)
      throw SystemError(file, "cannot open for writing", errno);
    out = &file_out;
  }
  Connection connection = connect(c);
  connection.send(watch_command(true, 0));
  io::SampleWriter writer(*out, {.with_temperature = true,
                                 .units = InputUnits::kG,
                                 .comment = "recorded by accelctl from " + c.socket_path});
  std::optional<std::int64_t> first_ns;
  while (!g_interrupted && (count == 0 || writer.written() < count)) {
    std::optional<protocol::Message> message;
    try {
      message = connection.read(500ms);
    } catch (const SystemError&) {
      if (g_interrupted)
        break;
      throw;
    }
    if (!message)
      continue;
    const auto* sample = std::get_if<protocol::Sample>(&*message);
    if (sample == nullptr || !sample->raw_g)
      continue;
    if (!first_ns)
      first_ns = sample->t_mono_ns;
    if (duration_s > 0.0 && static_cast<double>(sample->t_mono_ns - *first_ns) * 1e-9 > duration_s)
      break;
    Sample s;
    s.t_s = static_cast<double>(sample->t_mono_ns) * 1e-9;
    s.v = Eigen::Vector3d((*sample->raw_g)[0], (*sample->raw_g)[1], (*sample->raw_g)[2]);
    s.temp_c = sample->temp_c.value_or(std::nan(""));
    writer.write(s);
  }
  writer.flush();
  std::cerr << "accelctl: " << writer.written() << " samples written to " << file << "\n";
  return kExitOk;
}

}  // namespace accelcal::accelctl
