// accelcal-gpio-probe: checks the wiring the way accelcald will use it. Lists GPIO chips and
// lines, or opens the [gpio] lines of a configuration file and prints each button press (and
// what the daemon would do with it), data-ready edges, and plays LED patterns.
#include <poll.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <optional>

#include "accelcal/error.hpp"
#include "daemon/gpio/data_ready.hpp"
#include "daemon/gpio/gpio_controls.hpp"
#include "daemon/gpio/line_open.hpp"
#include "daemon/session_control.hpp"

namespace {

using namespace accelcal::gpio;

void list() {
  fmt::print("{}\n", libgpiod_version());
  for (const ChipInfo& c : list_chips()) {
    fmt::print("{} [{}] {} lines\n", c.path, c.label, c.num_lines);
    try {
      Chip chip(c.path);
      for (unsigned i = 0; i < c.num_lines; ++i) {
        const LineInfo l = chip.line_info(i);
        fmt::print("  line {:3}: {:16} {}\n", i, l.name.empty() ? "unnamed" : l.name,
                   l.used ? "used by " + l.consumer : "unused");
      }
    } catch (const accelcal::Error& e) {
      fmt::print("  {}\n", e.what());
    }
  }
}

std::optional<LedPattern> pattern_named(const std::string& name) {
  for (int i = 0; i <= static_cast<int>(LedPattern::failure); ++i)
    if (to_string(static_cast<LedPattern>(i)) == name)
      return static_cast<LedPattern>(i);
  return std::nullopt;
}

int watch(const std::string& config_path, int count, double timeout_s, const std::string& led,
          bool data_ready) {
  toml::table root = toml::parse_file(config_path);
  GpioConfig config = parse_gpio_config(root["gpio"].as_table(), config_path);
  config.required = true;  // the probe is for finding out what is wrong: fail loudly
  if (data_ready) {
    if (!config.data_ready)
      throw accelcal::Error(config_path, "no [gpio.data_ready] section");
    DataReadyLine line = DataReadyLine::open(*config.data_ready, config.consumer);
    fmt::print("data-ready: {} ({})\n", line.description(), libgpiod_version());
    std::fflush(stdout);
    int seen = 0;
    while (seen < count) {
      pollfd p{line.fd(), POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(timeout_s * 1000)) <= 0)
        throw accelcal::Error(config.data_ready->address.where, "no data-ready edge in time");
      std::array<std::int64_t, 16> t{};
      const std::size_t n = line.read(t);
      for (std::size_t i = 0; i < n && seen < count; ++i, ++seen)
        fmt::print("edge {} t_ns={}\n", seen, t[i]);
      std::fflush(stdout);
    }
    return 0;
  }

  // What the daemon would do with each press: the session's own rule (session_control.hpp),
  // following the state as the daemon would, so a second press finishes what the first began.
  using accelcal::daemon::ControlEffect;
  accelcal::daemon::SessionState state = accelcal::daemon::SessionState::kStreaming;
  int presses = 0;
  GpioControls gpio(config, [&](const Press& p) {
    const bool is_long = p.kind == PressKind::long_press;
    if (is_long && accelcal::daemon::long_press_levels(state)) {
      fmt::print("press long held_ms={} -> act record the carrier's level\n",
                 p.held_ns / 1'000'000);
      std::fflush(stdout);
      ++presses;
      return;
    }
    const auto rule = accelcal::daemon::control_rule(
        state, is_long ? accelcal::daemon::kLongPress : accelcal::daemon::kShortPress);
    const char* what = rule.effect == ControlEffect::kStart    ? "start calibration"
                       : rule.effect == ControlEffect::kFinish ? "finish calibration"
                       : rule.effect == ControlEffect::kCancel ? "cancel calibration"
                                                               : rule.refusal;
    fmt::print("press {} held_ms={} -> {} {}\n", is_long ? "long" : "short", p.held_ns / 1'000'000,
               rule.effect == ControlEffect::kRefuse ? "refused:" : "act", what);
    std::fflush(stdout);
    // A finish ends in streaming here: the probe has no solver.
    state = rule.effect == ControlEffect::kStart    ? accelcal::daemon::SessionState::kCalibrating
            : rule.effect == ControlEffect::kRefuse ? state
                                                    : accelcal::daemon::SessionState::kStreaming;
    ++presses;
  });
  if (!gpio.has_button() && count > 0)
    throw accelcal::Error(config_path, "no [gpio.button] section");
  fmt::print("button: {} ({})\n", gpio.button_description(), libgpiod_version());
  if (gpio.has_led())
    fmt::print("led: {}\n", gpio.led_description());
  if (!led.empty()) {
    const auto p = pattern_named(led);
    if (!p)
      throw accelcal::Error("--led-pattern", "unknown pattern '" + led + "'");
    gpio.show(*p);
  }
  std::fflush(stdout);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (presses < count || count == 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0)
      break;
    pollfd p{gpio.fd(), POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) > 0)
      gpio.dispatch();
  }
  const auto c = gpio.counters();
  fmt::print("counters: edges={} bounces_suppressed={} lost_edges={} read_errors={}\n", c.edges,
             c.bounces_suppressed, c.lost_edges, c.read_errors);
  if (count > 0 && presses < count) {
    fmt::print(stderr, "accelcal-gpio-probe: saw {} of {} presses before the timeout\n", presses,
               count);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Check accelcald's GPIO wiring: list chips, watch the button, play LED patterns"};
  bool do_list = false;
  std::string config;
  int count = 0;
  double timeout_s = 30;
  std::string led;
  bool data_ready = false;
  app.add_flag("--list", do_list, "list GPIO chips and their lines");
  app.add_option("--config", config, "accelcald.toml whose [gpio] lines to open");
  app.add_option("--count", count, "exit after this many presses (or data-ready edges)");
  app.add_option("--timeout", timeout_s, "give up after this many seconds");
  app.add_option("--led-pattern", led, "show this LED pattern while watching");
  app.add_flag("--data-ready", data_ready, "watch the data-ready line instead of the button");
  CLI11_PARSE(app, argc, argv);
  try {
    if (do_list || config.empty()) {
      list();
      return 0;
    }
    return watch(config, count, timeout_s, led, data_ready);
  } catch (const accelcal::Error& e) {
    fmt::print(stderr, "accelcal-gpio-probe: {}\n", e.what());
    return 2;
  } catch (const toml::parse_error& e) {
    fmt::print(stderr, "accelcal-gpio-probe: {}:{}:{}: {}\n", config, e.source().begin.line,
               e.source().begin.column, e.description());
    return 2;
  }
}
