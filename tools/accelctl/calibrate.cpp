// accelctl calibrate: follows a session on the terminal (orientations, the hold-still bar, the
// predicted error, where to turn next) until its CAL_RESULT.
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <iostream>
#include <optional>

#include "accelcal/error.hpp"
#include "commands.hpp"
#include "format.hpp"
#include "protocol/codec.hpp"
#include "protocol/connection.hpp"

namespace accelcal::accelctl {

namespace {

using namespace std::chrono_literals;

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

struct View {
  bool tty = false;
  std::size_t orientations = 0;
  std::size_t min_orientations = 3;
  double hold = 0.0;
  std::optional<double> predicted_mg;
  std::optional<protocol::Vector3> next;
  std::optional<std::string> next_hint;
  std::optional<protocol::Vector3> current;  // direction of the latest sample
  std::string line;                          // what is on the status line now

  void redraw() {
    if (!tty)
      return;
    std::string text = fmt::format("[{} poses] hold still {} {:3.0f}%", orientations,
                                   progress_bar(hold, 20), hold * 100.0);
    if (predicted_mg)
      text += fmt::format("  predicted {:.2f} mg", *predicted_mg);
    if (next_hint && next) {
      text += "  next: " + *next_hint;
      if (current)
        text += fmt::format(", {:.0f} deg away", angle_deg(*current, *next));
    } else if (orientations < min_orientations) {
      text += fmt::format("  turn to a new pose ({} more needed)", min_orientations - orientations);
    }
    if (text != line) {
      std::cout << "\r\033[K" << text << std::flush;
      line = text;
    }
  }
  // A line that stays above the status line.
  void print(const std::string& text) {
    if (tty)
      std::cout << "\r\033[K";
    std::cout << text << "\n";
    line.clear();
    redraw();
  }
};

}  // namespace

int cmd_calibrate(const Common& c, bool start, double max_wait_s) {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  protocol::Connection connection = protocol::Connection::connect(c.socket_path);
  if (!connection.read_until<protocol::Version>(c.timeout))
    throw Error(c.socket_path, "no VERSION greeting: is this accelcald's socket?");
  connection.send_line("?WATCH={\"enable\":true};\n");
  View view;
  view.tty = !c.json && ::isatty(STDOUT_FILENO) == 1;
  if (start)
    connection.send_line("?CALIBRATE;\n");
  else if (!c.json)
    view.print("following the running calibration session");
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(max_wait_s * 1000));
  bool cancel_sent = false;
  while (std::chrono::steady_clock::now() < deadline) {
    if (g_stop && !cancel_sent) {
      connection.send_line("?CANCEL;\n");
      cancel_sent = true;
      if (!c.json)
        view.print("interrupted: cancelling the session (the stored calibration is kept)");
    }
    std::optional<std::string> line;
    try {
      line = connection.read_line(200ms);
    } catch (const SystemError&) {
      if (g_stop)
        continue;
      throw;
    }
    if (!line)
      continue;
    protocol::Message message = protocol::decode(*line);
    if (auto* sample = std::get_if<protocol::Sample>(&message)) {
      view.current = sample->acc_mps2;
      view.redraw();
    } else if (auto* p = std::get_if<protocol::CalProgress>(&message)) {
      view.orientations = p->orientations;
      view.min_orientations = p->min_orientations;
      // A tilt-limited carrier's session aims at the reachable figure: that is the one to watch.
      view.predicted_mg =
          p->reachable_predicted_error_mg ? p->reachable_predicted_error_mg : p->predicted_error_mg;
      view.next = p->next_orientation;
      view.next_hint = p->next_hint;
      if (p->event == "hold") {
        view.hold = p->hold_progress;
        view.redraw();
      } else if (!c.json) {
        if (p->event == "orientation") {
          view.hold = 0.0;
          view.print(
              fmt::format("  pose {} collected: {}", p->orientations, p->message.value_or("")));
        } else if (p->event == "solution") {
          const std::string predicted =
              p->reachable_predicted_error_mg
                  ? fmt::format(
                        "{:.2f} mg within {:.0f} deg of rest ({:.1f} mg over all "
                        "directions)",
                        *p->reachable_predicted_error_mg, p->reachable_tilt_deg.value_or(0.0),
                        p->predicted_error_mg.value_or(NAN))
                  : fmt::format("{:.2f} mg", p->predicted_error_mg.value_or(NAN));
          view.print(fmt::format("  solution from {} poses: predicted error {}{}", p->orientations,
                                 predicted, p->next_hint ? "; next: " + *p->next_hint : ""));
        } else if (p->event == "started") {
          view.print("calibration started: hold the sensor still in one pose after another");
        } else if (p->event == "solving") {
          view.print(fmt::format("solving with {} poses{}", p->orientations,
                                 p->message ? ": " + *p->message : "..."));
        } else if (p->message) {
          view.print("  " + *p->message);
        }
      }
    } else if (auto* error = std::get_if<protocol::ErrorMessage>(&message)) {
      if (error->message.find("already") != std::string::npos) {
        if (!c.json)
          view.print("a session is already running: following it");
        continue;
      }
      if (view.tty)
        std::cout << "\n";
      throw Error("accelcald", error->message);
    } else if (auto* status = std::get_if<protocol::Status>(&message)) {
      if (status->message && !c.json && status->sensor != "ok")
        view.print("  sensor " + status->sensor + ": " + *status->message);
    } else if (auto* result = std::get_if<protocol::CalResult>(&message)) {
      if (c.json) {
        std::cout << *line << "\n";
      } else {
        view.print(fmt::format("calibration {}: {}", result->accepted ? "ACCEPTED" : "NOT accepted",
                               result->reason));
        if (!result->calibration.is_null())
          std::cout << format_calibration(result->calibration);
        if (result->accepted)
          std::cout
              << "its report (figures, to print): accelctl report -o calibration-report.html\n";
      }
      return result->accepted ? kExitOk : (g_stop ? kExitInterrupted : kExitRejected);
    }
  }
  if (view.tty)
    std::cout << "\n";
  throw Error("accelctl calibrate", "no result within --max-wait");
}

}  // namespace accelcal::accelctl
