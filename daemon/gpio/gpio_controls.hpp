// The operator's controls on GPIO, for the daemon's event loop: the calibration button and the
// status LED behind ONE file descriptor (an epoll fd holding the button's line request and a
// timer for debounce, long presses and LED blinking).
//
// Integration (daemon):
//   auto cfg = accelcal::gpio::parse_gpio_config(root["gpio"].as_table(), path);
//   accelcal::gpio::GpioControls gpio(cfg, [&](const accelcal::gpio::Press& p) {
//     // the session decides (daemon/session_control.hpp: a short press toggles, a long cancels)
//     session.request(p.kind == PressKind::long_press ? kLongPress : kShortPress, "button");
//   });
//   for (auto& msg : gpio.problems()) log.warn(msg);     // streaming goes on without them
//   loop.add_fd(gpio.fd(), EPOLLIN, [&](uint32_t) { gpio.dispatch(); });
//   gpio.show(LedPattern::calibrating);                 // on every state change
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/unique_fd.hpp"
#include "daemon/gpio/button_logic.hpp"
#include "daemon/gpio/chip_backend.hpp"
#include "daemon/gpio/gpio_config.hpp"
#include "daemon/gpio/led_pattern.hpp"

namespace accelcal::gpio {

class GpioControls {
 public:
  using PressHandler = std::function<void(const Press&)>;

  struct Counters {
    std::uint64_t edges = 0;               // raw edges read from the button line
    std::uint64_t bounces_suppressed = 0;  // edges the software debounce swallowed
    std::uint64_t lost_edges = 0;          // edges the kernel dropped (libgpiod 2)
    std::uint64_t read_errors = 0;
    std::uint64_t led_errors = 0;
  };

  // Opens the button and LED the configuration names (the data-ready line is DataReadyLine).
  // A line that cannot be opened throws accelcal::Error when config.required; otherwise that
  // control stays off and the reason is in problems().
  GpioControls(const GpioConfig& config, PressHandler on_press);
  GpioControls(const GpioControls&) = delete;
  GpioControls& operator=(const GpioControls&) = delete;
  ~GpioControls();  // turns the LED off

  // Watch for EPOLLIN and call dispatch(). Valid even when no line is open.
  int fd() const { return epoll_.get(); }
  // Reads edges, runs timers, calls the press handler, drives the LED. Never throws;
  // failures are counted. Exceptions from the press handler propagate.
  void dispatch();
  // Shows a pattern now (see led_pattern.hpp). Without an LED this only records it.
  void show(LedPattern pattern);

  bool has_button() const { return button_.has_value(); }
  bool has_led() const { return led_.has_value(); }
  bool button_pressed() const { return logic_ && logic_->pressed(); }
  // "/dev/gpiochip0 (gpio-sim.0-node0) line 3, active-low, pull-up, kernel debounce 30 ms"
  const std::string& button_description() const { return button_description_; }
  const std::string& led_description() const { return led_description_; }
  LedPattern led_pattern() const { return sequencer_.pattern(); }
  bool led_lit() const { return sequencer_.lit(); }
  const std::vector<std::string>& problems() const { return problems_; }
  Counters counters() const;

 private:
  void open_button(const ButtonConfig& config, const std::string& consumer);
  void open_led(const LedConfig& config, const std::string& consumer);
  void deliver(const std::vector<Press>& presses);
  void drive_led();
  void rearm();

  PressHandler on_press_;
  UniqueFd epoll_;
  UniqueFd timer_;
  std::optional<InputRequest> button_;
  std::optional<ButtonLogic> logic_;
  std::optional<OutputRequest> led_;
  LedSequencer sequencer_;
  bool led_written_ = false;
  bool led_state_ = false;
  std::string button_description_;
  std::string led_description_;
  std::vector<std::string> problems_;
  Counters counters_;
};

}  // namespace accelcal::gpio
