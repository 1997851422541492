// The `[gpio]` section of accelcald.toml: which lines are the calibration button, the status LED
// and the sensor's data-ready (INT) output, and how to drive them. Every line is optional.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

#include <toml++/toml.h>

namespace accelcal::gpio {

enum class Bias { as_is, disabled, pull_up, pull_down };
enum class Edge { rising, falling, both };
enum class DebounceMode { automatic, kernel, software };

// Which line: a chip ("gpiochip0", "/dev/gpiochip0", "0" or a chip label such as
// "pinctrl-bcm2711") and a line (offset "17" or a line name such as "GPIO17").
struct LineAddress {
  std::string chip = "gpiochip0";
  std::string line;
  std::string where;  // config position for messages ("accelcald.toml:42:8 [gpio.button]")
};

struct ButtonConfig {
  LineAddress address;
  Bias bias = Bias::pull_up;
  bool active_low = true;  // pressed = low: the press is the falling edge
  std::chrono::milliseconds debounce{30};
  DebounceMode debounce_mode = DebounceMode::automatic;  // kernel where offered, else software
  std::chrono::milliseconds long_press{2000};
};

struct LedConfig {
  LineAddress address;
  bool active_low = false;  // LED to ground through a resistor: on = high
};

struct DataReadyConfig {
  LineAddress address;
  Bias bias = Bias::as_is;
  Edge edge = Edge::rising;  // MPU6050 INT is active-high by default (INT_PIN_CFG.INT_LEVEL = 0)
};

struct GpioConfig {
  std::optional<ButtonConfig> button;
  std::optional<LedConfig> led;
  std::optional<DataReadyConfig> data_ready;
  bool required = false;               // true: a line that cannot be opened stops the daemon
  std::string consumer = "accelcald";  // the name `gpioinfo` shows as the lines' holder
};

// Parses the [gpio] table (nullptr or absent: all lines off). Unknown keys and wrong types
// throw accelcal::Error whose where() is "FILE:LINE:COL" of the offending node; `file` names the
// file when the table's source region has no path.
GpioConfig parse_gpio_config(const toml::table* gpio, std::string_view file = {});

std::string_view to_string(Bias bias);
std::string_view to_string(Edge edge);
std::string_view to_string(DebounceMode mode);

}  // namespace accelcal::gpio
